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

/// \brief How the initial words are chosen (see above).
enum class KMeansInit { RandomSamples, KMeansPlusPlus };
/// \brief What the update step does with a word that has no samples (see above).
enum class EmptyWordRule { KeepCentre, MoveToFarthest };

/// \brief Configuration of codebook learning (what the user chooses).
struct KMeansParams {
  int num_words = 1000;     ///< package: 1000
  int max_iterations = 50;  ///< package: 50 Lloyd iterations
  KMeansInit init = KMeansInit::RandomSamples;
  EmptyWordRule empty_words = EmptyWordRule::KeepCentre;  ///< package: KeepCentre
  std::uint64_t seed = 0;
  int num_threads = 0;  ///< OpenMP threads; 0 = all available
};

/// \brief What k-means learned, and how it went.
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

/// \brief Lloyd's k-means (see the header comment). Holds only the configuration: fit() is
/// const and may be called from several threads at once.
class KMeans {
 public:
  explicit KMeans(KMeansParams params = {}) : params_(params) {}
  const KMeansParams& params() const { return params_; }

  /// \brief Learns num_words centres.
  /// \param samples  d x n, one sample per column, n >= num_words.
  /// \return the centres (d x num_words), the final assignments and the objective history;
  ///         identical for any num_threads.
  /// \throws std::invalid_argument (naming the numbers) when n < num_words, when the
  ///         samples are empty or hold NaN/Inf, or when parameters are out of range.
  KMeansResult fit(const Eigen::MatrixXf& samples) const;

 private:
  KMeansParams params_;
};

/// \brief Index of the nearest centre (columns of `centers`) for every column of `samples`,
/// by the float distance expansion k-means uses (ties: the lowest index).
/// \param num_threads  OpenMP threads (0 = all); the result does not depend on it.
/// \throws std::invalid_argument on a dimension mismatch or no centres.
std::vector<int> assignToNearest(const Eigen::MatrixXf& samples, const Eigen::MatrixXf& centers,
                                 int num_threads = 0);

/// \brief Codebook training samples: from frame `frame_index`, `per_frame` descriptors chosen
/// without replacement with the seed deriveSeed(seed, frame_index) (all of them when the
/// frame has fewer). Per-frame seeds make the sample independent of the order frames are
/// processed in. Package default: 10 per frame.
/// \return frame.dim() x min(per_frame, frame.size()). \throws std::invalid_argument for
///         per_frame < 0.
Eigen::MatrixXf sampleFrameDescriptors(const LocalDescriptors& frame, int per_frame,
                                       std::uint64_t seed, std::uint64_t frame_index);

/// \brief The same for a list of frames (frame i uses frame_index i), concatenated in order;
/// empty frames are skipped.
/// \throws std::invalid_argument when two non-empty frames have different dimensions.
Eigen::MatrixXf sampleDescriptors(const std::vector<LocalDescriptors>& frames, int per_frame,
                                  std::uint64_t seed);

}  // namespace kdes::pooling
