#pragma once
// The design matrix of chosen frames of a feature store FILE, block by block (training and
// scoring out of core: the features of a run larger than memory).
//
// The store's rows (frames) are cut into ranges of `block_rows` consecutive rows; block k
// holds the chosen frames (`rows`, ascending) that fall in range k (ranges without a chosen
// frame are dropped). read(k) reads, descriptor by descriptor, the rows from the block's
// first to its last chosen frame (one HDF5 hyperslab each), keeps the chosen columns and
// applies the classifier's design transform (ObjectClassifier::designMatrix: the power
// transform, the block normalisation, the block weights) to them: the same columns
// designMatrix() gives on the whole matrix. Memory while reading: one descriptor's row
// range, plus the block's features and its design columns (bytesPerRow()).
//
// Integrity: row reads are not checked against the entries' checksums (only a whole read
// can be); the caller verifies each descriptor once (FeatureStoreReader::verify) first.
#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <vector>

#include "kdes/learning/blocked_dual_cd_svm.h"
#include "kdes/pipeline/classifier.h"
#include "kdes/pipeline/feature_store.h"

namespace kdes::pipeline {

/// \brief Blocks of design columns of a store's frames (see the header comment).
class StoreDesignBlocks : public learning::SampleBlocks {
 public:
  /// \param reader      the open store (must outlive this object).
  /// \param design      a classifier after prepareDesign() (or trained) on fixed-design
  ///                    descriptors, all held by the store (must outlive this object).
  /// \param rows        the frames, store rows in ascending order without repeats.
  /// \param block_rows  store rows per range, >= 1.
  /// \throws std::invalid_argument for no rows, rows out of order or outside the store,
  ///         block_rows < 1, or a descriptor the store lacks.
  StoreDesignBlocks(const FeatureStoreReader& reader, const ObjectClassifier& design, std::vector<int> rows,
                    long block_rows);
  Eigen::Index dim() const override { return dim_; }
  std::size_t blocks() const override { return starts_.size() - 1; }
  std::size_t start(std::size_t b) const override { return starts_.at(b); }
  void read(std::size_t b, Eigen::MatrixXf& out) override;

  /// \brief The frames, in sample order (sample i is store row rows()[i]).
  const std::vector<int>& rows() const { return rows_; }
  /// \brief How many row-range reads (one per descriptor per read()) were made.
  std::size_t storeReads() const { return reads_; }

  /// \brief Bytes a read holds per store row of a block over descriptors of these dimensions
  /// (the largest descriptor's raw row, the row's features and its design column).
  static std::uint64_t bytesPerRow(const std::vector<Eigen::Index>& dims);

 private:
  const FeatureStoreReader& reader_;
  const ObjectClassifier& design_;
  std::vector<int> rows_;
  std::vector<std::size_t> starts_;  ///< sample index where each block starts, then rows_.size()
  Eigen::Index dim_ = 0;
  std::size_t reads_ = 0;
};

}  // namespace kdes::pipeline
