// k-means codebooks (see kmeans.h for the maths and the determinism rules).
#include "kdes/pooling/kmeans.h"

#include <omp.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <stdexcept>
#include <string>

#include "kdes/core/sampling.h"
#include "serial_product.h"

namespace kdes::pooling {
namespace {

// Samples per assignment block: the unit of parallel work, fixed so that the float
// arithmetic of a sample never depends on how many threads there are.
constexpr Eigen::Index kBlock = 1024;

int threadCount(int requested) { return requested > 0 ? requested : omp_get_max_threads(); }

// Nearest centre of every sample by the float expansion ||x||^2 - 2 x.c + ||c||^2.
void assignBlocks(const Eigen::MatrixXf& X, const Eigen::MatrixXf& C, int threads,
                  std::vector<int>& a) {
  const Eigen::Index n = X.cols(), K = C.cols();
  const Eigen::VectorXf cn = C.colwise().squaredNorm().transpose();
  const Eigen::Index blocks = (n + kBlock - 1) / kBlock;
  a.resize(static_cast<std::size_t>(n));
#pragma omp parallel for schedule(dynamic, 1) num_threads(threads)
  for (Eigen::Index b = 0; b < blocks; ++b) {
    const Eigen::Index b0 = b * kBlock, len = std::min(kBlock, n - b0);
    Eigen::MatrixXf dots(K, len);
    detail::serialProductAtB(C, X.middleCols(b0, len), dots);
    for (Eigen::Index j = 0; j < len; ++j) {
      float best = std::numeric_limits<float>::infinity();
      int best_k = 0;
      for (Eigen::Index k = 0; k < K; ++k) {
        const float v = cn[k] - 2.f * dots(k, j);
        if (v < best) {
          best = v;
          best_k = static_cast<int>(k);
        }
      }
      a[static_cast<std::size_t>(b0 + j)] = best_k;
    }
  }
}

// Exact squared distance of each sample to its centre (double), and their sum J.
double exactDistances(const Eigen::MatrixXf& X, const Eigen::MatrixXf& C, const std::vector<int>& a,
                      int threads, std::vector<double>& dist) {
  const Eigen::Index n = X.cols();
  dist.resize(static_cast<std::size_t>(n));
#pragma omp parallel for schedule(static) num_threads(threads)
  for (Eigen::Index i = 0; i < n; ++i)
    dist[static_cast<std::size_t>(i)] =
        (X.col(i).cast<double>() - C.col(a[static_cast<std::size_t>(i)]).cast<double>())
            .squaredNorm();
  // Fixed-order sum: independent of the thread count.
  return std::accumulate(dist.begin(), dist.end(), 0.0);
}

// Centres = means of their members; empty words keep their centre or move onto the
// farthest samples. Returns the number of empty words.
int updateCenters(const Eigen::MatrixXf& X, const std::vector<int>& a, const std::vector<double>& dist,
                  EmptyWordRule rule, int threads, Eigen::MatrixXf& C) {
  const Eigen::Index d = X.rows(), K = C.cols(), n = X.cols();
  // Members of each word in ascending sample order (counting sort).
  std::vector<int> start(static_cast<std::size_t>(K) + 1, 0);
  for (int k : a) ++start[static_cast<std::size_t>(k) + 1];
  for (Eigen::Index k = 0; k < K; ++k) start[k + 1] += start[k];
  std::vector<int> members(static_cast<std::size_t>(n));
  {
    std::vector<int> fill(start.begin(), start.end() - 1);
    for (Eigen::Index i = 0; i < n; ++i) members[fill[a[i]]++] = static_cast<int>(i);
  }
  std::vector<int> empty;
  for (Eigen::Index k = 0; k < K; ++k)
    if (start[k] == start[k + 1]) empty.push_back(static_cast<int>(k));
#pragma omp parallel for schedule(dynamic, 16) num_threads(threads)
  for (Eigen::Index k = 0; k < K; ++k) {
    const int b = start[k], e = start[k + 1];
    if (b == e) continue;
    Eigen::VectorXd sum = Eigen::VectorXd::Zero(d);
    for (int m = b; m < e; ++m) sum += X.col(members[m]).cast<double>();
    C.col(k) = (sum / static_cast<double>(e - b)).cast<float>();
  }
  if (!empty.empty() && rule == EmptyWordRule::MoveToFarthest) {
    // Farthest samples first; ties by lowest index.
    std::vector<int> order(static_cast<std::size_t>(n));
    std::iota(order.begin(), order.end(), 0);
    const std::size_t take = std::min(empty.size(), order.size());
    std::partial_sort(
        order.begin(), order.begin() + static_cast<long>(take), order.end(),
        [&](int i, int j) { return dist[i] > dist[j] || (dist[i] == dist[j] && i < j); });
    for (std::size_t e = 0; e < take; ++e) C.col(empty[e]) = X.col(order[e]);
  }
  return static_cast<int>(empty.size());
}

Eigen::MatrixXf initRandomSamples(const Eigen::MatrixXf& X, int K, std::uint64_t seed) {
  const std::vector<int> idx = core::sampleWithoutReplacement(static_cast<int>(X.cols()), K, seed);
  Eigen::MatrixXf C(X.rows(), K);
  for (int k = 0; k < K; ++k) C.col(k) = X.col(idx[k]);
  return C;
}

Eigen::MatrixXf initPlusPlus(const Eigen::MatrixXf& X, int K, std::uint64_t seed, int threads) {
  const Eigen::Index n = X.cols();
  core::SeededRng rng(seed);
  Eigen::MatrixXf C(X.rows(), K);
  std::vector<float> nearest(static_cast<std::size_t>(n), std::numeric_limits<float>::infinity());
  Eigen::Index pick = static_cast<Eigen::Index>(rng.below(static_cast<std::uint64_t>(n)));
  for (int k = 0; k < K; ++k) {
    C.col(k) = X.col(pick);
    if (k + 1 == K) break;
    const Eigen::VectorXf c = X.col(pick);
#pragma omp parallel for schedule(static) num_threads(threads)
    for (Eigen::Index i = 0; i < n; ++i)
      nearest[i] = std::min(nearest[i], (X.col(i) - c).squaredNorm());
    const double total = std::accumulate(nearest.begin(), nearest.end(), 0.0);
    if (!(total > 0)) {
      // Every sample coincides with a chosen centre: fall back to a uniform draw.
      pick = static_cast<Eigen::Index>(rng.below(static_cast<std::uint64_t>(n)));
      continue;
    }
    const double target = rng.uniform() * total;
    double acc = 0;
    pick = n - 1;
    for (Eigen::Index i = 0; i < n; ++i) {
      acc += nearest[i];
      if (acc > target && nearest[i] > 0) {
        pick = i;
        break;
      }
    }
  }
  return C;
}

}  // namespace

std::vector<int> assignToNearest(const Eigen::MatrixXf& samples, const Eigen::MatrixXf& centers,
                                 int num_threads) {
  if (samples.rows() != centers.rows())
    throw std::invalid_argument("assignToNearest: samples have " + std::to_string(samples.rows()) +
                                " rows, centres " + std::to_string(centers.rows()));
  if (centers.cols() == 0) throw std::invalid_argument("assignToNearest: no centres");
  std::vector<int> a;
  assignBlocks(samples, centers, threadCount(num_threads), a);
  return a;
}

KMeansResult KMeans::fit(const Eigen::MatrixXf& X) const {
  const KMeansParams& p = params_;
  if (p.num_words < 1)
    throw std::invalid_argument("KMeans: num_words must be >= 1, got " +
                                std::to_string(p.num_words));
  if (p.max_iterations < 0)
    throw std::invalid_argument("KMeans: max_iterations must be >= 0, got " +
                                std::to_string(p.max_iterations));
  if (X.rows() == 0 || X.cols() == 0)
    throw std::invalid_argument("KMeans: no samples (empty sample matrix)");
  if (X.cols() < p.num_words)
    throw std::invalid_argument(
        "KMeans: " + std::to_string(X.cols()) + " samples for " + std::to_string(p.num_words) +
        " words: need at least as many samples as words (sample more descriptors "
        "per frame, use more frames, or learn fewer words)");
  if (!X.allFinite()) throw std::invalid_argument("KMeans: the samples contain NaN or Inf");
  const int threads = threadCount(p.num_threads);

  KMeansResult r;
  r.centers = p.init == KMeansInit::KMeansPlusPlus ? initPlusPlus(X, p.num_words, p.seed, threads)
                                                   : initRandomSamples(X, p.num_words, p.seed);
  std::vector<double> dist;
  assignBlocks(X, r.centers, threads, r.assignments);
  r.objective.push_back(exactDistances(X, r.centers, r.assignments, threads, dist));
  std::vector<int> next;
  for (int it = 0; it < p.max_iterations; ++it) {
    const int empty = updateCenters(X, r.assignments, dist, p.empty_words, threads, r.centers);
    r.empty_cluster_moves += empty;
    ++r.iterations;
    assignBlocks(X, r.centers, threads, next);
    r.objective.push_back(exactDistances(X, r.centers, next, threads, dist));
    const bool same = next == r.assignments;
    r.assignments.swap(next);
    // Kept empty words do not move: unchanged assignments are then a fixed point too.
    if (same && (empty == 0 || p.empty_words == EmptyWordRule::KeepCentre)) {
      r.converged = true;
      break;
    }
  }
  return r;
}

Eigen::MatrixXf sampleFrameDescriptors(const LocalDescriptors& frame, int per_frame,
                                       std::uint64_t seed, std::uint64_t frame_index) {
  if (per_frame < 0) throw std::invalid_argument("sampleFrameDescriptors: per_frame must be >= 0");
  const std::vector<int> idx =
      core::sampleWithoutReplacement(frame.size(), per_frame, core::deriveSeed(seed, frame_index));
  Eigen::MatrixXf out(frame.dim(), static_cast<Eigen::Index>(idx.size()));
  for (std::size_t i = 0; i < idx.size(); ++i)
    out.col(static_cast<Eigen::Index>(i)) = frame.values.col(idx[i]);
  return out;
}

Eigen::MatrixXf sampleDescriptors(const std::vector<LocalDescriptors>& frames, int per_frame,
                                  std::uint64_t seed) {
  std::vector<Eigen::MatrixXf> parts;
  Eigen::Index total = 0, dim = -1;
  for (std::size_t f = 0; f < frames.size(); ++f) {
    if (frames[f].empty()) continue;
    if (dim >= 0 && frames[f].dim() != dim)
      throw std::invalid_argument("sampleDescriptors: frame " + std::to_string(f) +
                                  " has dimension " + std::to_string(frames[f].dim()) +
                                  ", earlier frames " + std::to_string(dim));
    dim = frames[f].dim();
    parts.push_back(sampleFrameDescriptors(frames[f], per_frame, seed, f));
    total += parts.back().cols();
  }
  Eigen::MatrixXf out(std::max<Eigen::Index>(dim, 0), total);
  Eigen::Index c = 0;
  for (const auto& m : parts) {
    out.middleCols(c, m.cols()) = m;
    c += m.cols();
  }
  return out;
}

}  // namespace kdes::pooling
