#pragma once
// k-means codebooks for EMK pooling.
//
// Given samples x_1..x_n (the columns of a d x n matrix) and K words, Lloyd's algorithm
// alternates
//   assignment:  a_i = argmin_k ||x_i - c_k||^2          (ties: the lowest k)
//   update:      c_k = mean of the x_i with a_i = k
// and never increases the objective J = sum_i ||x_i - c_{a_i}||^2. It stops after
// `max_iterations` updates or when no assignment changes.
//
// Initialisation: K distinct random samples (default; seeded) or k-means++ (Arthur and
// Vassilvitskii 2007: each next centre drawn with probability proportional to the
// squared distance to the nearest centre chosen so far; seeded).
//
// Empty clusters (`empty_words`): a word that loses all its samples either keeps its
// centre (EmptyWordRule::KeepCentre, the package's kmeans_bo: the update step only
// recomputes words that have members; the word may win samples back later) or is moved
// onto the sample that is farthest from its own centre (EmptyWordRule::MoveToFarthest;
// ties: lowest index; several empty words take the next farthest ones; that sample then
// has distance 0 to a centre, so J cannot increase). Either way J never increases; the
// number of empty words met (summed over the update steps) is reported.
//
// Package defaults (kdes_2.0): 10 descriptors sampled per training frame, 1000 words,
// 50 Lloyd iterations. Assignment distances use the expansion
// ||x||^2 - 2 x.c + ||c||^2 in float (one GEMM per block of samples); sums and the
// reported objective are accumulated in double in a fixed order, so the result depends
// only on the data and the seed, never on the number of threads.
#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "kdes/core/local_descriptors.h"

namespace kdes::pooling {

enum class KMeansInit { RandomSamples, KMeansPlusPlus };
/// What the update step does with a word that has no samples (see above).
enum class EmptyWordRule { KeepCentre, MoveToFarthest };

/// Configuration of codebook learning (what the user chooses).
struct KMeansParams {
  int num_words = 1000;     ///< package: 1000
  int max_iterations = 50;  ///< package: 50 Lloyd iterations
  KMeansInit init = KMeansInit::RandomSamples;
  EmptyWordRule empty_words = EmptyWordRule::KeepCentre;  ///< package: KeepCentre
  std::uint64_t seed = 0;
  int num_threads = 0;  ///< OpenMP threads; 0 = all available
};

/// What k-means learned, and how it went.
struct KMeansResult {
  Eigen::MatrixXf centers;       ///< d x num_words, one word per column
  std::vector<int> assignments;  ///< word of each sample after the last assignment step
  /// J after each assignment step: objective[0] for the initial centres, then one value
  /// per completed iteration (non-increasing up to float rounding of the assignment).
  std::vector<double> objective;
  int iterations = 0;           ///< update steps performed
  bool converged = false;       ///< stopped because no assignment changed
  int empty_cluster_moves = 0;  ///< empty words met over the update steps (moved or kept)
};

class KMeans {
 public:
  explicit KMeans(KMeansParams params = {}) : params_(params) {}
  const KMeansParams& params() const { return params_; }

  /// Learns num_words centres from the columns of `samples` (d x n, n >= num_words).
  /// Throws std::invalid_argument (naming the numbers) when n < num_words, when the
  /// samples are empty or hold NaN/Inf, or when parameters are out of range.
  KMeansResult fit(const Eigen::MatrixXf& samples) const;

 private:
  KMeansParams params_;
};

/// Index of the nearest centre (columns of `centers`) for every column of `samples`.
std::vector<int> assignToNearest(const Eigen::MatrixXf& samples, const Eigen::MatrixXf& centers,
                                 int num_threads = 0);

/// Codebook training samples: from frame `frame_index`, `per_frame` descriptors chosen
/// without replacement with the seed deriveSeed(seed, frame_index) (all of them when the
/// frame has fewer). Per-frame seeds make the sample independent of the order frames are
/// processed in. Package default: 10 per frame.
Eigen::MatrixXf sampleFrameDescriptors(const LocalDescriptors& frame, int per_frame,
                                       std::uint64_t seed, std::uint64_t frame_index);

/// The same for a list of frames (frame i uses frame_index i), concatenated in order.
Eigen::MatrixXf sampleDescriptors(const std::vector<LocalDescriptors>& frames, int per_frame,
                                  std::uint64_t seed);

}  // namespace kdes::pooling
