// Design columns of a store's frames, block by block (see store_design_blocks.h).
#include "kdes/pipeline/store_design_blocks.h"

#include <algorithm>
#include <stdexcept>
#include <utility>

namespace kdes::pipeline {

StoreDesignBlocks::StoreDesignBlocks(const FeatureStoreReader& reader, const ObjectClassifier& design,
                                     std::vector<int> rows, long block_rows)
    : reader_(reader), design_(design), rows_(std::move(rows)) {
  if (block_rows < 1) throw std::invalid_argument("store blocks: a block holds at least one row");
  if (rows_.empty()) throw std::invalid_argument("store blocks: no frames");
  const long n = static_cast<long>(reader.metadata().size());
  for (std::size_t i = 0; i < rows_.size(); ++i) {
    if (rows_[i] < 0 || rows_[i] >= n)
      throw std::invalid_argument("store blocks: frame " + std::to_string(rows_[i]) + " is outside the store's " +
                                  std::to_string(n));
    if (i > 0 && rows_[i] <= rows_[i - 1]) throw std::invalid_argument("store blocks: frames not in ascending order");
  }
  for (const auto& d : design_.descriptors()) dim_ += reader_.dim(d);
  long range = -1;
  for (std::size_t i = 0; i < rows_.size(); ++i) {
    const long r = rows_[i] / block_rows;
    if (r != range) {
      starts_.push_back(i);
      range = r;
    }
  }
  starts_.push_back(rows_.size());
}

void StoreDesignBlocks::read(std::size_t b, Eigen::MatrixXf& out) {
  const std::size_t s0 = starts_.at(b), s1 = starts_.at(b + 1);
  const int first = rows_[s0], last = rows_[s1 - 1];
  const auto n = static_cast<Eigen::Index>(s1 - s0);
  const bool contiguous = static_cast<std::size_t>(last - first + 1) == s1 - s0;
  out.resize(0, 0);  // the previous block's columns go before this block's are read
  FeatureSet X;
  Eigen::MatrixXf raw;
  for (const auto& d : design_.descriptors()) {
    reader_.readRows(d, first, last - first + 1, raw);
    ++reads_;
    if (contiguous) {
      X[d] = std::move(raw);
      raw = Eigen::MatrixXf();
      continue;
    }
    Eigen::MatrixXf picked(raw.rows(), n);
    for (Eigen::Index k = 0; k < n; ++k) picked.col(k) = raw.col(rows_[s0 + static_cast<std::size_t>(k)] - first);
    X[d] = std::move(picked);
  }
  raw = Eigen::MatrixXf();
  out = design_.designMatrix(X);
}

std::uint64_t StoreDesignBlocks::bytesPerRow(const std::vector<Eigen::Index>& dims) {
  std::uint64_t total = 0, largest = 0;
  for (const Eigen::Index d : dims) {
    total += static_cast<std::uint64_t>(d);
    largest = std::max<std::uint64_t>(largest, static_cast<std::uint64_t>(d));
  }
  return sizeof(float) * (largest + 2 * total);
}

}  // namespace kdes::pipeline
