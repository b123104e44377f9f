#pragma once
// Efficient match kernel (EMK) pooling with constrained kernel SVD and a spatial pyramid
// (Bo and Sminchisescu, "Efficient match kernels between sets of features", NIPS 2009;
// used by Bo, Ren, Fox, IROS 2011).
//
// The mean match kernel between two descriptor sets X and Y,
//   K(X, Y) = 1/(|X||Y|) sum_{x in X} sum_{y in Y} k(x, y),   k(x, y) = exp(-gamma ||x - y||^2),
// is made finite with K words b_1..b_K (a k-means codebook):
//   k_B(x)  = [k(x, b_1), ..., k(x, b_K)]^T                     word-kernel vector
//   K_B     = [k(b_i, b_j)] + ridge I                            word Gram matrix (ridge 1e-6)
//   G       = upper Cholesky factor of inv(K_B), G^T G = inv(K_B) (MATLAB chol(inv(K_B)))
//   F(X)    = G * mean_{x in X} k_B(x)
// so F(X) . F(Y) = kbar_X^T inv(K_B) kbar_Y is the Nystrom approximation of K(X, Y); with
// the words equal to all descriptors it is K(X, Y) itself (up to the ridge). Any G' with
// G'^T G' = inv(K_B) gives the same inner products, but the power transform applied
// before the SVM is not rotation invariant, so the package's G is used exactly.
//
// Spatial pyramid: for each level p (default 1, 2, 3) the image extent W x H is cut into
// p x p cells. Positions are continuous, 0-based (x = column); the package works on the
// 1-based x + 1 and puts it in column ceil((x + 1) / (W / p)) (cksvd_emk), so here
//   cx = min(max(ceil((x + 1) p / W) - 1, 0), p - 1)
// and row cy likewise with y and H, cell cy * p + cx (row-major): column k holds
// x + 1 in (k W / p, (k + 1) W / p], a position on an inner boundary belongs to the
// left / upper cell. This is the package's assignment exactly for the package's own
// positions (image patches: top-left + 7.5, 0-based; cloud keypoints: reference pixel
// + 0.5, 0-based), and it matters: the earlier rule, floor(x p / W) on the reference pixel,
// put about one cloud keypoint in six in a neighbouring cell at some level (docs/results.md:
// spin 77.0 -> 78.2 % on the shared sample). Deviation: at the far edge the package's ceil can give
// column p + 1 (cloud keypoints on the last pixel column/row when (W - 20) mod 8 = 0), which
// it then counts in the next row's first cell or drops; here it is clamped to the last
// cell (measured: no accuracy difference).
// Each cell's vector F(cell) is multiplied by its level weight w_p = (1/p^2) / sum_q(1/q^2)
// (0.735, 0.184, 0.082 for 1, 2, 3); the feature is all cells, level by level, each cell
// K values: length K * sum p^2 (14 K). An empty cell gives zeros.
//
// strongest_per_word (package step, not in the EMK paper; default on, as in the package
// whose recorded accuracies we compare against): within a cell, each descriptor's
// best-matching word is argmax_k k(x, b_k); for each word only the descriptor with the
// largest such value is kept (ties: the first descriptor), and the cell's mean runs over
// the kept descriptors only. This suppresses repeated near-identical patches.
//
// Descriptors whose column holds NaN or Inf (undescribable points) are ignored.
//
// Precision: the squared distances ||x - b||^2 = ||x||^2 + ||b||^2 - 2 x.b are formed in
// double (as the package does). In float this sum cancels: size descriptors have
// ||x||^2 of about 10 and lie within about 1e-3 of their words, so float rounding
// (about 1e-6) blurs the word-kernel vector, which G (entries near 1000 for the size and
// spin codebooks) and the power transform then amplify: 11 points of 51-way category
// accuracy on depth-only data (docs/results.md). Likewise the product G * (cell means):
// G's entries are near 1000 and the product cancels to O(1), so it is formed in double
// (float cost another 6 points there). The word kernels themselves and the stored G are
// float (measured: no loss).
//
// Speed: one double GEMM (K x d times d x N) for the word-descriptor dots plus N K exps,
// then G (upper triangular, double) times the K x cells matrix of cell means.
#include <Eigen/Core>
#include <vector>

#include "kdes/core/local_descriptors.h"

namespace kdes::pooling {

/// \brief Configuration of EMK pooling (what the user chooses).
struct EMKParams {
  double gamma = 0;  ///< word kernel width; > 0 (package values: emk_defaults.h)
  std::vector<int> pyramid_levels{1, 2, 3};  ///< p x p cells per level; every p >= 1
  bool strongest_per_word = true;  ///< package behaviour; false = plain EMK mean
  double ridge = 1e-6;             ///< added to K_B's diagonal (package: 1e-6)
};

/// \brief What EMK learns: the codebook and its G (saved in model files by pooling::saveEMK).
struct EMKModel {
  Eigen::MatrixXf words;  ///< d x K, one word per column
  Eigen::MatrixXf G;      ///< K x K upper triangular, G^T G = inv(K_B)
  double gamma = 0;       ///< the gamma G was computed with
  double ridge = 0;       ///< the ridge G was computed with
};

/// \brief EMK pooling of a frame's local descriptors into one object-level vector (see the
/// header comment for the maths).
///
/// Thread-safety: once fitted, const members (pool, poolMany, wordKernels) may be called
/// from several threads at once; OpenBLAS is set to one thread (process-wide, the first
/// time EMK uses it) so that frames pooled in parallel neither oversubscribe nor depend on
/// the thread count.
class EMK {
 public:
  /// \throws std::invalid_argument for gamma not finite and > 0, ridge < 0, no pyramid
  ///         level or a level < 1.
  explicit EMK(EMKParams params);
  const EMKParams& params() const { return params_; }

  /// \brief Computes G from the codebook, in double precision.
  /// \param words  d x K codebook, one word per column, K >= 1 (pooling::KMeans centres).
  /// \throws std::invalid_argument for empty or non-finite words; std::runtime_error when
  ///         K_B + ridge I is not numerically positive definite (e.g. many duplicate words).
  void fit(const Eigen::MatrixXf& words);
  /// \brief Installs a learned model (e.g. loaded from a file).
  /// \throws std::invalid_argument when its shapes are inconsistent or its gamma / ridge
  ///         differ from params() (relative 1e-12).
  void setModel(EMKModel model);
  /// \brief Whether a model is installed (by fit() or setModel()).
  bool isFitted() const { return model_.words.cols() > 0; }
  /// \brief The learned model. \throws std::logic_error when not fitted.
  const EMKModel& model() const;

  /// \brief K, the codebook size (0 when not fitted).
  int numWords() const { return static_cast<int>(model_.words.cols()); }
  /// \brief sum of p^2 over the pyramid levels (14 for 1, 2, 3).
  int numCells() const;
  /// \brief Length of a pooled feature: numCells() * numWords().
  int featureDim() const { return numCells() * numWords(); }

  /// \brief The pooled feature of one frame.
  /// \param descriptors  values d x n (d as the codebook), positions 2 x n in pixels of an
  ///                     image_width x image_height extent; columns with NaN/Inf values or
  ///                     positions are ignored.
  /// \return featureDim() values, cells level by level (row-major within a level), K each;
  ///         zeros when no descriptor is usable.
  /// \throws std::logic_error when not fitted; std::invalid_argument on a dimension
  ///         mismatch, values and positions of different counts, or a non-positive image
  ///         size with usable descriptors.
  Eigen::VectorXf pool(const LocalDescriptors& descriptors) const;
  /// \brief pool() for many frames, in parallel over the frames.
  /// \param num_threads  OpenMP threads (0 = all); results are identical for any count.
  /// \return featureDim() x frames.size(), one column per frame.
  /// \throws std::invalid_argument naming a frame that failed and why (as pool()).
  Eigen::MatrixXf poolMany(const std::vector<LocalDescriptors>& frames, int num_threads = 0) const;

  /// \brief Word kernels k(x_j, b_k) for the columns of X (d x N).
  /// \return K x N. \throws std::logic_error when not fitted; std::invalid_argument on a
  ///         dimension mismatch.
  Eigen::MatrixXf wordKernels(const Eigen::MatrixXf& X) const;

  /// \brief Cell of a 0-based pixel position within level p (row-major, 0..p^2-1), by the
  /// rule in the header comment; positions outside the extent are clamped to the border cells.
  static int cellIndex(double x, double y, int width, int height, int p);
  /// \brief Level weights (1/p^2) / sum_q (1/q^2), one per level, in the given order.
  static std::vector<double> levelWeights(const std::vector<int>& levels);

 private:
  EMKParams params_;
  EMKModel model_;
  Eigen::MatrixXd words_d_;         ///< the words in double (distances, see Precision)
  Eigen::VectorXd word_sqnorms_d_;  ///< their squared norms
  Eigen::MatrixXd G_d_;             ///< G in double (the product G * cell means, see Precision)
};

/// \brief G = upper Cholesky factor of inv(exp(-gamma ||b_i - b_j||^2) + ridge I), in double.
/// \param words  d x K codebook. \return K x K upper triangular.
/// \throws std::runtime_error when K_B + ridge I or its inverse is not positive definite.
Eigen::MatrixXd emkProjection(const Eigen::MatrixXf& words, double gamma, double ridge);

/// \brief sign(x) |x|^alpha elementwise, in place (package: alpha = 0.3, applied to pooled
/// features before the linear SVM; combined descriptors are concatenated first).
void powerTransformInPlace(Eigen::MatrixXf& X, double alpha = 0.3);
/// \brief The same, returning a transformed copy of X.
Eigen::MatrixXf powerTransform(const Eigen::MatrixXf& X, double alpha = 0.3);

}  // namespace kdes::pooling
