#pragma once
// The dual coordinate descent of dual_cd_svm.h over samples that arrive in blocks (a design
// matrix too large for memory, read from a file block by block): the same problem and
// stopping rule, the samples never all in memory at once.
//
// For every binary problem (one-vs-rest, as trainDualCD):
//   min_w  1/2 ||w||^2 + C sum_i loss(1 - y_i w . x_i)
// solved in the dual by coordinate descent; kept in memory: w (dim (+1) doubles per class),
// a_i per sample and class, ||x_i||^2 per sample (computed the first time its block is
// read) and a shrinking flag per sample and class. One outer iteration (epoch):
//   the blocks in a seeded random order (core::SeededRng(deriveSeed(seed, epoch)), shared
//   by the classes); each block is read once, and every class that has not stopped visits
//   the block's samples it has not shrunk in its own seeded permutation
//   (deriveSeed(deriveSeed(seed, 1 + class), epoch * blocks + block)), with liblinear's
//   clipped Newton step and shrinking rule (a sample whose projected gradient PG shows it
//   stays at a bound, beyond last epoch's PG extremes, leaves the class's active set);
//   at the end of the epoch a class stops when max PG - min PG over all samples it visited
//   is <= eps and none was shrunk (otherwise every sample becomes active again), or after
//   max_iter epochs.
// A block is read only when some class still has an active sample in it. Classes are
// solved in parallel within a block (`threads`); each class's path depends only on the
// seed, so the result is identical for any thread count. The optimum is trainDualCD's
// (the primal is strictly convex); the path is not liblinear's, so weights agree to the
// stopping tolerance (tests: within 1e-3 relative at eps 1e-4).
//
// Cost per epoch: one read of every block that still has active samples (the first epoch
// reads all), plus the dot products and updates of the active samples for each class.
#include <Eigen/Core>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "kdes/learning/dual_cd_svm.h"

namespace kdes::learning {

/// \brief Samples of a design matrix delivered block by block: block b holds the samples
/// [start(b), start(b + 1)), start(0) = 0 and start(blocks()) = the sample count.
class SampleBlocks {
 public:
  virtual ~SampleBlocks() = default;
  /// \brief The features per sample.
  virtual Eigen::Index dim() const = 0;
  /// \brief The number of blocks (>= 1).
  virtual std::size_t blocks() const = 0;
  /// \brief The first sample of block b; start(blocks()) is the sample count.
  virtual std::size_t start(std::size_t b) const = 0;
  /// \brief Block b's samples as the columns of `out` (resized to dim() x its size).
  /// May be called from one thread at a time; must give the same values on every call.
  virtual void read(std::size_t b, Eigen::MatrixXf& out) = 0;
};

/// \brief Blocks of the columns of an in-memory matrix (tests, and scoring in blocks).
class MatrixSampleBlocks : public SampleBlocks {
 public:
  /// \param X           dim x N samples (kept by reference: must outlive this object).
  /// \param block_size  samples per block (the last may be smaller), >= 1.
  /// \throws std::invalid_argument for block_size < 1 or an empty X.
  MatrixSampleBlocks(const Eigen::MatrixXf& X, std::size_t block_size);
  Eigen::Index dim() const override { return X_.rows(); }
  std::size_t blocks() const override;
  std::size_t start(std::size_t b) const override;
  void read(std::size_t b, Eigen::MatrixXf& out) override;

 private:
  const Eigen::MatrixXf& X_;
  std::size_t block_size_;
};

/// \brief How a blocked training went, beyond the per-class DualCDStats.
struct BlockedDualCDStats {
  int epochs = 0;                ///< outer iterations (the largest of the classes')
  std::size_t block_reads = 0;   ///< SampleBlocks::read calls
};

/// \brief Trains one-vs-rest L2-regularised linear SVMs by dual coordinate descent over
/// blocks of samples (see the header comment).
/// \param blocks   the samples (sample i in block b with start(b) <= i < start(b + 1)).
/// \param y        class of sample i, in [0, K), one per sample.
/// \param K        number of classes, >= 2.
/// \param params   C, eps, loss, bias, max_iter, seed, threads (params.order is not used:
///                 the orders are this solver's own, above).
/// \param stats    optional; one entry per column of W.
/// \param run      optional; epochs and block reads.
/// \return W as trainDualCD returns it: (dim + 1 if bias) x (K == 2 ? 1 : K).
/// \throws std::invalid_argument for bad sizes or parameters (as trainDualCD), a block of
///         the wrong shape, or non-finite features.
Eigen::MatrixXd trainDualCDBlocked(SampleBlocks& blocks, const std::vector<int>& y, int K, const DualCDParams& params,
                                   std::vector<DualCDStats>* stats = nullptr, BlockedDualCDStats* run = nullptr);

/// \brief Bytes trainDualCDBlocked keeps besides the blocks: W ((dim + 1 if bias) x classes
/// doubles) and per sample ||x||^2, its class, and per class a_i and a shrinking flag.
/// \param dim features per sample; \param K classes (>= 2); \param samples sample count.
std::uint64_t blockedDualCDStateBytes(std::size_t dim, int K, std::size_t samples, bool bias);

}  // namespace kdes::learning
