// Dual coordinate descent over blocks of samples (see blocked_dual_cd_svm.h).
#include "kdes/learning/blocked_dual_cd_svm.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>
#include <utility>

#include <omp.h>

#include "kdes/core/dense_dot.h"
#include "kdes/core/sampling.h"

namespace kdes::learning {

MatrixSampleBlocks::MatrixSampleBlocks(const Eigen::MatrixXf& X, std::size_t block_size)
    : X_(X), block_size_(block_size) {
  if (block_size < 1) throw std::invalid_argument("MatrixSampleBlocks: a block holds at least one sample");
  if (X.cols() == 0 || X.rows() == 0) throw std::invalid_argument("MatrixSampleBlocks: no samples");
}

std::size_t MatrixSampleBlocks::blocks() const {
  return (static_cast<std::size_t>(X_.cols()) + block_size_ - 1) / block_size_;
}

std::size_t MatrixSampleBlocks::start(std::size_t b) const {
  return std::min(b * block_size_, static_cast<std::size_t>(X_.cols()));
}

void MatrixSampleBlocks::read(std::size_t b, Eigen::MatrixXf& out) {
  const auto s = static_cast<Eigen::Index>(start(b)), e = static_cast<Eigen::Index>(start(b + 1));
  out = X_.middleCols(s, e - s);
}

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// One binary problem's state (class c against the rest, or class 0 against class 1).
struct BinaryState {
  std::vector<double> alpha;
  std::vector<char> active;             // per sample: not shrunk
  std::vector<std::size_t> block_active;  // per block: active samples in it
  std::size_t active_count = 0;
  double pg_max_old = kInf, pg_min_old = -kInf, pg_max_new = -kInf, pg_min_new = kInf;
  int iter = 0;
  bool done = false, converged = true;
};

}  // namespace

Eigen::MatrixXd trainDualCDBlocked(SampleBlocks& blocks, const std::vector<int>& y, int K, const DualCDParams& prm,
                                   std::vector<DualCDStats>* stats, BlockedDualCDStats* run) {
  if (!(prm.C > 0)) throw std::invalid_argument("trainDualCDBlocked: C must be > 0");
  if (!(prm.eps > 0)) throw std::invalid_argument("trainDualCDBlocked: eps must be > 0");
  if (prm.max_iter < 1) throw std::invalid_argument("trainDualCDBlocked: max_iter must be >= 1");
  if (K < 2) throw std::invalid_argument("trainDualCDBlocked: need at least two classes");
  const std::size_t nb = blocks.blocks();
  if (nb < 1 || blocks.start(0) != 0) throw std::invalid_argument("trainDualCDBlocked: no blocks");
  const std::size_t l = blocks.start(nb);
  if (l == 0 || l != y.size())
    throw std::invalid_argument("trainDualCDBlocked: " + std::to_string(l) + " samples but " +
                                std::to_string(y.size()) + " labels");
  for (std::size_t b = 0; b < nb; ++b)
    if (blocks.start(b + 1) <= blocks.start(b)) throw std::invalid_argument("trainDualCDBlocked: an empty block");
  for (const int c : y)
    if (c < 0 || c >= K)
      throw std::invalid_argument("trainDualCDBlocked: class " + std::to_string(c) + " is outside [0, " +
                                  std::to_string(K) + ")");
  const auto dim = static_cast<std::size_t>(blocks.dim());
  const bool bias = prm.bias >= 0;
  const double diag = prm.hinge ? 0.0 : 0.5 / prm.C;
  const double upper = prm.hinge ? prm.C : kInf;
  const int nr_w = K == 2 ? 1 : K;
  const auto w_size = static_cast<Eigen::Index>(dim) + (bias ? 1 : 0);
  const int threads = prm.threads > 0 ? prm.threads : omp_get_max_threads();

  Eigen::MatrixXd W = Eigen::MatrixXd::Zero(w_size, nr_w);
  std::vector<double> QD(l, 0.0);
  std::vector<char> seen(nb, 0);
  std::vector<BinaryState> st(static_cast<std::size_t>(nr_w));
  for (auto& s : st) {
    s.alpha.assign(l, 0.0);
    s.active.assign(l, 1);
    s.active_count = l;
    s.block_active.resize(nb);
    for (std::size_t b = 0; b < nb; ++b) s.block_active[b] = blocks.start(b + 1) - blocks.start(b);
  }
  auto sign = [&](int c, std::size_t i) { return (K == 2 ? y[i] == 0 : y[i] == c) ? 1.0 : -1.0; };

  BlockedDualCDStats rs;
  Eigen::MatrixXf block;
  std::vector<std::size_t> order(nb);
  for (int epoch = 0;; ++epoch) {
    bool any = false;
    for (const auto& s : st) any = any || !s.done;
    if (!any) break;
    rs.epochs = epoch + 1;
    for (auto& s : st)
      if (!s.done) s.pg_max_new = -kInf, s.pg_min_new = kInf;
    // The blocks' order of this epoch (Fisher-Yates, one stream shared by the classes).
    for (std::size_t b = 0; b < nb; ++b) order[b] = b;
    core::SeededRng brng(core::deriveSeed(prm.seed, static_cast<std::uint64_t>(epoch)));
    for (std::size_t k = 0; k + 1 < nb; ++k) std::swap(order[k], order[k + brng.below(nb - k)]);
    for (const std::size_t b : order) {
      bool needed = false;
      for (const auto& s : st) needed = needed || (!s.done && s.block_active[b] > 0);
      if (!needed) continue;
      const std::size_t s0 = blocks.start(b), n = blocks.start(b + 1) - s0;
      blocks.read(b, block);
      ++rs.block_reads;
      if (static_cast<std::size_t>(block.rows()) != dim || static_cast<std::size_t>(block.cols()) != n)
        throw std::invalid_argument("trainDualCDBlocked: block " + std::to_string(b) + " is " +
                                    std::to_string(block.rows()) + " x " + std::to_string(block.cols()) + ", expected " +
                                    std::to_string(dim) + " x " + std::to_string(n));
      if (!seen[b]) {
        if (!block.allFinite()) throw std::invalid_argument("trainDualCDBlocked: the training features contain NaN or Inf");
        for (std::size_t k = 0; k < n; ++k)
          QD[s0 + k] = diag + core::squaredNormFloat(block.col(static_cast<Eigen::Index>(k)).data(), dim) +
                       (bias ? prm.bias * prm.bias : 0.0);
        seen[b] = 1;
      }
#pragma omp parallel for schedule(dynamic, 1) num_threads(threads)
      for (int c = 0; c < nr_w; ++c) {
        BinaryState& s = st[static_cast<std::size_t>(c)];
        if (s.done || s.block_active[b] == 0) continue;
        double* w = W.col(c).data();
        std::vector<std::size_t> idx;
        idx.reserve(s.block_active[b]);
        for (std::size_t k = 0; k < n; ++k)
          if (s.active[s0 + k]) idx.push_back(k);
        core::SeededRng rng(core::deriveSeed(core::deriveSeed(prm.seed, 1 + static_cast<std::uint64_t>(c)),
                                             static_cast<std::uint64_t>(epoch) * nb + b));
        for (std::size_t k = 0; k + 1 < idx.size(); ++k) std::swap(idx[k], idx[k + rng.below(idx.size() - k)]);
        for (const std::size_t k : idx) {
          const std::size_t i = s0 + k;
          const float* x = block.col(static_cast<Eigen::Index>(k)).data();
          const double yi = sign(c, i);
          double wx = core::dotFloatDouble(x, w, dim);
          if (bias) wx += w[dim] * prm.bias;
          const double G = yi * wx - 1 + s.alpha[i] * diag;
          double PG = 0;
          if (s.alpha[i] == 0) {
            if (G > s.pg_max_old) {  // stays at the lower bound: shrink
              s.active[i] = 0;
              --s.active_count;
              --s.block_active[b];
              continue;
            }
            if (G < 0) PG = G;
          } else if (s.alpha[i] == upper) {
            if (G < s.pg_min_old) {  // stays at the upper bound: shrink
              s.active[i] = 0;
              --s.active_count;
              --s.block_active[b];
              continue;
            }
            if (G > 0) PG = G;
          } else {
            PG = G;
          }
          s.pg_max_new = std::max(s.pg_max_new, PG);
          s.pg_min_new = std::min(s.pg_min_new, PG);
          if (std::fabs(PG) > 1.0e-12) {
            const double old = s.alpha[i];
            s.alpha[i] = std::min(std::max(old - G / QD[i], 0.0), upper);
            const double d = (s.alpha[i] - old) * yi;
            core::axpyFloatDouble(d, x, w, dim);
            if (bias) w[dim] += d * prm.bias;
          }
        }
      }
    }
    for (auto& s : st) {  // the stopping rule of each class over all its samples
      if (s.done) continue;
      ++s.iter;
      if (s.pg_max_new - s.pg_min_new <= prm.eps) {
        if (s.active_count == l) {
          s.done = true;
          continue;
        }
        std::fill(s.active.begin(), s.active.end(), 1);  // shrunk samples come back for a final check
        s.active_count = l;
        for (std::size_t b = 0; b < nb; ++b) s.block_active[b] = blocks.start(b + 1) - blocks.start(b);
        s.pg_max_old = kInf;
        s.pg_min_old = -kInf;
      } else {
        s.pg_max_old = s.pg_max_new <= 0 ? kInf : s.pg_max_new;
        s.pg_min_old = s.pg_min_new >= 0 ? -kInf : s.pg_min_new;
      }
      if (s.iter >= prm.max_iter) {
        s.done = true;
        s.converged = false;
      }
    }
  }
  if (stats) {
    stats->assign(static_cast<std::size_t>(nr_w), DualCDStats{});
    for (int c = 0; c < nr_w; ++c) {
      const BinaryState& s = st[static_cast<std::size_t>(c)];
      DualCDStats& o = (*stats)[static_cast<std::size_t>(c)];
      o.iterations = s.iter;
      o.converged = s.converged;
      double v = W.col(c).squaredNorm();
      for (std::size_t i = 0; i < l; ++i) {
        v += s.alpha[i] * (s.alpha[i] * diag - 2);
        o.support_vectors += s.alpha[i] > 0;
      }
      o.objective = v / 2;
    }
  }
  if (run) *run = rs;
  return W;
}

std::uint64_t blockedDualCDStateBytes(std::size_t dim, int K, std::size_t samples, bool bias) {
  const std::uint64_t nr_w = K == 2 ? 1 : static_cast<std::uint64_t>(std::max(K, 2));
  const std::uint64_t w = (dim + (bias ? 1 : 0)) * nr_w * sizeof(double);
  const std::uint64_t per_sample = sizeof(double) + sizeof(int) + nr_w * (sizeof(double) + 1) + sizeof(std::size_t);
  return w + per_sample * samples;
}

}  // namespace kdes::learning
