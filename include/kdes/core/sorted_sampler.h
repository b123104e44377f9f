#pragma once
// A reusable-workspace form of core::sampleWithoutReplacement (sampling.h) for hot loops:
// the same partial Fisher-Yates shuffle with the same generator, so exactly the same
// sorted sample, without allocating or filling an n-element index array per call (the
// identity permutation is kept between calls and only the touched positions restored;
// the sorted output comes from a bitmap scan).
#include <cstdint>
#include <vector>

namespace kdes::core {

class SortedSampler {
 public:
  /// out = sampleWithoutReplacement(n, k, seed).
  void sample(int n, int k, std::uint64_t seed, std::vector<int>& out);

 private:
  std::vector<int> perm_;  ///< identity between calls
  std::vector<int> touched_;
  std::vector<std::uint64_t> bits_;  ///< zero between calls
};

}  // namespace kdes::core
