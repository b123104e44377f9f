#pragma once
// Seeded sampling shared by every descriptor that subsamples points, and by codebook
// learning. A portable generator (SplitMix64) and a portable bounded draw, so results
// depend only on the seed, never on the standard library or the thread count.
//
// Sampling k distinct indices of [0, n) (without replacement), one API, two modes:
//   Sorted  partial Fisher-Yates shuffle: for i = 0..k-1, swap position i with
//           i + below(n - i); the first k values, returned ascending. O(n) per call the
//           first time, O(k + n / 64) after (the workspace keeps the identity permutation
//           and restores only the touched positions; the sorted output is a bitmap scan).
//   Floyd   Floyd's algorithm: for j = n - k .. n - 1, draw t in [0, j]; take t if new,
//           else j. O(k); returned in generation order. For a small sample of a large set.
// Both give all of [0, n) in order when k >= n, and nothing when k <= 0 or n <= 0. The two
// modes draw different samples for the same seed; each mode's sample depends only on
// (n, k, seed), never on what the sampler drew before.
#include <cstdint>
#include <vector>

namespace kdes::core {

/// \brief SplitMix64: small, fast, statistically good, identical everywhere.
class SeededRng {
 public:
  /// \param seed  the whole state: equal seeds give equal streams
  explicit SeededRng(std::uint64_t seed) : state_(seed) {}
  /// \brief The next 64 random bits.
  std::uint64_t next();
  /// \brief Uniform integer in [0, n) (n > 0), by Lemire's multiply-shift with rejection.
  std::uint64_t below(std::uint64_t n);
  /// \brief Uniform double in [0, 1) (53 random bits).
  double uniform();

 private:
  std::uint64_t state_;
};

/// \brief Seed for item `index` of a stream seeded by `seed`: lets each keypoint or frame
/// have its own generator, so results do not depend on the order threads take items in.
std::uint64_t deriveSeed(std::uint64_t seed, std::uint64_t index);

/// \brief How k distinct indices are drawn (see the header comment).
enum class SampleMode {
  Sorted,  ///< partial Fisher-Yates shuffle, ascending output
  Floyd,   ///< Floyd's O(k) algorithm, output in generation order
};

/// \brief Draws k distinct indices of [0, n), reusing its workspace between calls: one
/// object per thread in a hot loop (not thread-safe; copies are independent).
class IndexSampler {
 public:
  /// \param mode  the algorithm, and so the sample and its order, for a given seed
  explicit IndexSampler(SampleMode mode = SampleMode::Sorted) : mode_(mode) {}

  SampleMode mode() const { return mode_; }

  /// \brief Writes min(k, n) distinct values of [0, n) to `out` (replaced).
  /// \param n     size of the set (n <= 0: nothing)
  /// \param k     sample size (k >= n: all of [0, n) in order; k <= 0: nothing)
  /// \param seed  the sample is a function of (mode, n, k, seed) only
  /// \param out   the sample: ascending (Sorted) or in generation order (Floyd)
  void sample(int n, int k, std::uint64_t seed, std::vector<int>& out);

 private:
  void sampleSorted(int n, int k, std::uint64_t seed, std::vector<int>& out);
  void sampleFloyd(int n, int k, std::uint64_t seed, std::vector<int>& out);

  SampleMode mode_;
  std::vector<int> perm_;            ///< Sorted: the identity permutation between calls
  std::vector<int> touched_;         ///< Sorted: swap targets of the current call
  std::vector<std::uint64_t> bits_;  ///< the chosen values; all zero between calls
};

/// \brief One-shot form: IndexSampler(mode).sample(n, k, seed, out), returned.
std::vector<int> sampleWithoutReplacement(int n, int k, std::uint64_t seed, SampleMode mode = SampleMode::Sorted);

}  // namespace kdes::core
