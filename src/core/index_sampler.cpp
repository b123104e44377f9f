// k distinct indices of [0, n) for a seed: the two modes of IndexSampler (see
// kdes/core/sampling.h).
#include <utility>

#include "kdes/core/sampling.h"

namespace kdes::core {

void IndexSampler::sample(int n, int k, std::uint64_t seed, std::vector<int>& out) {
  out.clear();
  if (n <= 0) return;
  if (k >= n) {
    out.resize(static_cast<std::size_t>(n));
    for (int v = 0; v < n; ++v) out[static_cast<std::size_t>(v)] = v;
    return;
  }
  if (k <= 0) return;
  const std::size_t words = (static_cast<std::size_t>(n) + 63) / 64;
  if (bits_.size() < words) bits_.resize(words, 0);
  if (mode_ == SampleMode::Sorted)
    sampleSorted(n, k, seed, out);
  else
    sampleFloyd(n, k, seed, out);
}

void IndexSampler::sampleSorted(int n, int k, std::uint64_t seed, std::vector<int>& out) {
  const std::size_t N = static_cast<std::size_t>(n);
  if (perm_.size() < N) {
    const std::size_t old = perm_.size();
    perm_.resize(N);
    for (std::size_t v = old; v < N; ++v) perm_[v] = static_cast<int>(v);
  }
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
  // The ascending sample by a bitmap scan (clearing the bitmap as it goes).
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

void IndexSampler::sampleFloyd(int n, int k, std::uint64_t seed, std::vector<int>& out) {
  SeededRng rng(seed);
  out.reserve(static_cast<std::size_t>(k));
  for (int j = n - k; j < n; ++j) {
    int t = static_cast<int>(rng.below(static_cast<std::uint64_t>(j) + 1));
    std::uint64_t& w = bits_[static_cast<std::size_t>(t) >> 6];
    const std::uint64_t bit = 1ULL << (t & 63);
    if (w & bit) {
      t = j;  // j itself is new: every earlier draw was at most j - 1
      bits_[static_cast<std::size_t>(t) >> 6] |= 1ULL << (t & 63);
    } else {
      w |= bit;
    }
    out.push_back(t);
  }
  for (int t : out) bits_[static_cast<std::size_t>(t) >> 6] = 0;
}

std::vector<int> sampleWithoutReplacement(int n, int k, std::uint64_t seed, SampleMode mode) {
  std::vector<int> out;
  IndexSampler(mode).sample(n, k, seed, out);
  return out;
}

}  // namespace kdes::core
