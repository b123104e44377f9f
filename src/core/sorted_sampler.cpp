#include "kdes/core/sorted_sampler.h"

#include <utility>

#include "kdes/core/sampling.h"

namespace kdes::core {

void SortedSampler::sample(int n, int k, std::uint64_t seed, std::vector<int>& out) {
  out.clear();
  if (n <= 0) return;
  if (k >= n) {
    out.resize(static_cast<std::size_t>(n));
    for (int v = 0; v < n; ++v) out[static_cast<std::size_t>(v)] = v;
    return;
  }
  if (k <= 0) return;
  const std::size_t N = static_cast<std::size_t>(n);
  if (perm_.size() < N) {
    const std::size_t old = perm_.size();
    perm_.resize(N);
    for (std::size_t v = old; v < N; ++v) perm_[v] = static_cast<int>(v);
  }
  if (bits_.size() < (N + 63) / 64) bits_.resize((N + 63) / 64, 0);
  // The shuffle of sampleWithoutReplacement, step for step.
  SeededRng rng(seed);
  touched_.clear();
  for (int i = 0; i < k; ++i) {
    const int j = i + static_cast<int>(rng.below(static_cast<std::uint64_t>(n - i)));
    std::swap(perm_[static_cast<std::size_t>(i)], perm_[static_cast<std::size_t>(j)]);
    touched_.push_back(j);
  }
  for (int i = 0; i < k; ++i) {
    const int v = perm_[static_cast<std::size_t>(i)];
    bits_[static_cast<std::size_t>(v) >> 6] |= std::uint64_t(1) << (v & 63);
  }
  // Restore the identity (positions 0..k-1 and every swap target).
  for (int i = 0; i < k; ++i) perm_[static_cast<std::size_t>(i)] = i;
  for (int j : touched_) perm_[static_cast<std::size_t>(j)] = j;
  out.reserve(static_cast<std::size_t>(k));
  const std::size_t words = (N + 63) / 64;
  for (std::size_t w = 0; w < words; ++w) {
    std::uint64_t b = bits_[w];
    bits_[w] = 0;
    while (b) {
      out.push_back(static_cast<int>(w * 64 + static_cast<std::size_t>(__builtin_ctzll(b))));
      b &= b - 1;
    }
  }
}

}  // namespace kdes::core
