#pragma once
// The classifier on object-level features (what kdes_train fits and kdes_predict uses).
//
//   one EMK descriptor   sign(x)|x|^power, then a linear SVM (liblinear -s 1 -c 10, no
//                        bias, one-vs-rest: the package's setting)
//   covariance alone     standardised per dimension, then an RBF SVM (libsvm) whose C and
//                        gamma are chosen by k-fold cross-validation on the training set
//                        (on a seeded, class-stratified subsample of rbf_grid_frames of
//                        it when it is larger), then trained once on every training frame
//   several descriptors  each block transformed as above (EMK: power; covariance:
//                        standardised), then each block scaled to unit L2 norm per frame
//                        (block_normalization "l2", default) or left as is ("none", the
//                        package's plain concatenation), then each block multiplied by
//                        its weight (block_weights, default 1), concatenated, linear SVM.
//
// Block weights. A block's weight w scales its share of the linear kernel by w^2: with
// unit-norm blocks, x . x' = sum_b w_b^2 cos(x_b, x'_b). Weights apply only when several
// descriptors are combined. They are given (block_weights), or chosen automatically
// (auto_block_weights) by cross-validation on the TRAINING frames only: the training
// frames are split into folds by `groups` (kdes_train: the video number, so instance-lso
// trains on video 1 and validates on video 4, then the reverse); without at least two
// groups, a seeded 2-fold split. Starting from the given weights (default 1), coordinate
// descent over the blocks in order: each block tries every value of block_weight_grid
// and keeps the one with the most correct validation frames over all folds (a tie keeps
// the current value, then the earlier grid value); passes repeat until nothing changes
// (at most block_weight_passes). Deterministic; the chosen weights are stored in the model.
// Scores: linear SVM decision values per class; RBF SVM the fraction of pairwise votes.
//
// Late fusion (combination "late-fusion", an option). Instead of one SVM on the concatenation, one
// classifier per descriptor (as that descriptor alone: power + linear SVM, covariance
// standardised + RBF SVM); the recogniser's score of a class is sum_d w_d s_d S_d, S_d
// the descriptor's score. Scales s_d and weights w_d come from the TRAINING frames only:
// the frames are split into folds by `groups` (one fold per distinct value; kdes_train
// and the protocols pass folds by instance for category labels and the video for
// instance labels, eval::validationGroups), or a seeded 3-fold split without two groups;
// each descriptor's classifier is trained on the other folds and scores the held-out fold.
// s_d = 1 / (standard deviation of those out-of-fold scores), so the blocks' scores are
// on one scale; w_d by coordinate descent over fusion_weight_grid from all ones (each
// block in turn tries each value and keeps one that gives strictly more correct
// out-of-fold frames; passes until nothing changes), 0 dropping a descriptor. Then every
// descriptor's classifier is trained on all frames. Deterministic; weights and scales are
// stored in the model and reported by blockWeights().
#include <Eigen/Core>
#include <map>
#include <string>
#include <vector>

#include "kdes/io/model_archive.h"
#include "kdes/learning/feature_scaler.h"
#include "kdes/learning/blocked_dual_cd_svm.h"
#include "kdes/learning/kernel_svm.h"
#include "kdes/learning/linear_svm.h"

namespace kdes::pipeline {

/// \brief Configuration of an ObjectClassifier (the defaults are the package's).
struct ClassifierParams {
  double power = 0.3;                        ///< package power transform
  std::string block_normalization = "l2";    ///< "l2" or "none" (several descriptors)
  learning::LinearSVMParams linear;          ///< package: -s 1 -c 10, no bias
  learning::KernelSVMParams kernel;          ///< RBF
  std::vector<double> Cs{1, 10, 100, 1000};  ///< covariance grid search
  std::vector<double> gammas{0.001, 0.01, 0.1, 1};
  int folds = 5;
  /// Covariance alone: the (C, gamma) grid search runs on at most this many training frames,
  /// a seeded class-stratified subsample (learning::stratifiedSubsample with `seed`), and
  /// the SVM is then trained once on every frame; 0 = the grid on every frame. With at most
  /// this many frames the grid sees every frame (the plain grid search's answer). The
  /// grid's cost grows about quadratically with its frames (BENCHMARKS.md, "RBF SVM at
  /// scale"). Stored in the model when it subsampled. libsvm's kernel cache of every fit is
  /// kernel.cache_mb (per fold fit running at once; it bounds the cache, not a reservation).
  std::size_t rbf_grid_frames = 4000;
  std::uint64_t seed = 1;
  int threads = 0;
  /// Weight of each block by descriptor name after the block normalisation (several
  /// descriptors only); a descriptor not listed has weight 1. Values must be finite and > 0.
  std::map<std::string, double> block_weights;
  bool auto_block_weights = false;                  ///< choose them by cross-validation (see above)
  std::vector<double> block_weight_grid{0.5, 1, 2};  ///< candidate weights per block
  int block_weight_passes = 2;                      ///< coordinate-descent passes at most
  /// Several descriptors: "concatenation" (default: one SVM on the stacked blocks;
  /// block_normalization, block_weights, auto_block_weights apply) or "late-fusion" (above;
  /// measured below concatenation on depth-only category recognition, docs/results.md).
  /// Given block weights or auto_block_weights are the concatenation's and imply it.
  std::string combination = "concatenation";
  std::vector<double> fusion_weight_grid{0, 0.5, 1, 2};  ///< candidate late-fusion weights
};

/// \brief Feature matrices by descriptor name, dim x N (one column per frame, the same frames
/// in the same order in every block).
using FeatureSet = std::map<std::string, Eigen::MatrixXf>;

/// \brief The classifier on object-level features (see the header comment). Const members
/// may be called from several threads at once; fit*() modify the object.
class ObjectClassifier {
 public:
  /// \throws std::invalid_argument for a block normalisation other than "l2"/"none", an
  ///         unknown combination, an invalid block weight or weight grid.
  explicit ObjectClassifier(ClassifierParams params = {});

  /// \brief Trains on every frame of X (replacing any model).
  /// \param X            features by descriptor name (FeatureExtractor's output stacked).
  /// \param descriptors  names of the blocks to use (all must be in `X`).
  /// \param labels       class name of every frame; at least two classes.
  /// \param groups       optional, one per frame (e.g. the video number): the folds of the
  ///                     automatic block-weight choice and of late fusion.
  /// \throws std::invalid_argument for missing blocks, blocks of different frame counts,
  ///         mismatched label or group counts, fewer than two classes, or what the SVMs
  ///         reject (learning::LinearSVM::fit, learning::KernelSVM::fit).
  void fit(const FeatureSet& X, const std::vector<std::string>& descriptors, const std::vector<std::string>& labels,
           const std::vector<int>& groups = {});
  /// \brief The same on the frames X.col(columns[i]) only (labels[i], groups[i] are frame
  /// columns[i]'s): the design matrix is gathered from X directly, so no copy of the
  /// training frames' features is made first (memory: X + the design matrix).
  void fitColumns(const FeatureSet& X, const std::vector<int>& columns, const std::vector<std::string>& descriptors,
                  const std::vector<std::string>& labels, const std::vector<int>& groups = {});
  /// \brief Whether fit*() or load() has installed a model.
  bool isFitted() const { return !classes_.empty(); }

  // ---- one design matrix for every frame (no copy of the features) ----
  /// \brief True when the design matrix of `descriptors` does not depend on the training frames:
  /// no covariance block (standardised with training statistics) and no automatic block
  /// weights. It can then be built once for all frames (takeDesign) and every split trained
  /// and scored on its columns (fitDesign, scoresDesign, predictDesign), with the same
  /// results as fit()/predict() on copies of those frames.
  bool fixedDesign(const std::vector<std::string>& descriptors) const;
  /// \brief The design matrix of every frame of X over `descriptors`.
  /// \throws std::logic_error unless fixedDesign(descriptors); std::invalid_argument for a
  ///         missing block or blocks of different frame counts.
  /// Each block of X is released (emptied) as soon as it is in the matrix, so the peak
  /// memory is X plus one block, not twice X.
  Eigen::MatrixXf takeDesign(FeatureSet& X, const std::vector<std::string>& descriptors);
  /// \brief Trains on the columns `columns` of a takeDesign() matrix of the same descriptors.
  void fitDesign(const Eigen::MatrixXf& D, const std::vector<int>& columns, const std::vector<std::string>& descriptors,
                 const std::vector<std::string>& labels);
  /// \brief scores() of the frames D.col(columns[i]) of a takeDesign() matrix.
  Eigen::MatrixXd scoresDesign(const Eigen::MatrixXf& D, const std::vector<int>& columns) const;
  /// \brief predict() of the frames D.col(columns[i]) of a takeDesign() matrix.
  std::vector<std::string> predictDesign(const Eigen::MatrixXf& D, const std::vector<int>& columns) const;

  // ---- out of core: the design matrix in blocks of frames (store_design_blocks.h) ----
  /// \brief Makes designMatrix() usable before training, for a design that does not depend on
  /// the training frames (fixedDesign(descriptors)): sets the blocks and their weights.
  /// \throws std::logic_error unless fixedDesign(descriptors).
  void prepareDesign(const std::vector<std::string>& descriptors);
  /// \brief Trains the linear SVM on design columns delivered block by block (a design matrix
  /// that does not fit in memory; learning::LinearSVM::fitBlocks): labels[i] is sample i's.
  /// The blocks must hold designMatrix() columns of `descriptors` (after prepareDesign()).
  /// \throws std::logic_error unless fixedDesign(descriptors); std::invalid_argument for
  ///         mismatched label counts, fewer than two classes, or what fitBlocks rejects.
  void fitBlocks(learning::SampleBlocks& blocks, const std::vector<std::string>& descriptors,
                 const std::vector<std::string>& labels);

  /// \brief The class names, in the row order of scores().
  const std::vector<std::string>& classes() const { return classes_; }
  /// \brief The blocks used, in design-matrix order.
  const std::vector<std::string>& descriptors() const { return descriptors_; }
  /// \brief classes() x N scores of the frames of X (every block of descriptors() needed);
  /// larger is more likely. \throws std::logic_error when not trained;
  ///         std::invalid_argument for a missing block or a dimension mismatch.
  Eigen::MatrixXd scores(const FeatureSet& X) const;
  /// \brief The class of the largest score of every frame of X. \throws as scores().
  std::vector<std::string> predict(const FeatureSet& X) const;
  /// \brief Training diagnostics: convergence warnings, chosen C/gamma, chosen block weights.
  const std::vector<std::string>& notes() const { return notes_; }
  /// \brief The weight of every block used (1 for a single descriptor): given or chosen by fit().
  const std::map<std::string, double>& blockWeights() const { return weights_; }
  /// \brief The matrix the SVM sees (one column per frame): per block the power transform (EMK)
  /// or standardisation (covariance), the block normalisation and the block weight,
  /// blocks stacked in descriptors() order. Needs a fitted classifier (or prepareDesign()).
  Eigen::MatrixXf designMatrix(const FeatureSet& X) const { return design(X); }

  /// \brief Writes the trained classifier (parameters, scalers, SVMs, weights) into `group`.
  void save(io::ModelArchive& archive, const std::string& group) const;
  /// \brief Reads a classifier written by save().
  /// \throws io::ModelFileError naming the file when an entry is missing or inconsistent.
  static ObjectClassifier load(const io::ModelArchive& archive, const std::string& group);

 private:
  bool usesKernel() const { return descriptors_.size() == 1 && descriptors_[0] == "covariance"; }
  void useDescriptors(const std::vector<std::string>& descriptors);  ///< descriptors_, given weights_
  void setClasses(const std::vector<std::string>& labels, std::vector<int>& y);
  void fitLinear(const Eigen::MatrixXf& D, const std::vector<Eigen::Index>* columns, const std::vector<int>& y);
  Eigen::MatrixXd linearScores(const Eigen::MatrixXd& dv, Eigen::Index n) const;
  /// One block's rows of the design matrix (its transform, normalisation, weight) for the
  /// frames `columns` of B (all when null), written into `out` (B.rows() x frames).
  void blockDesign(const Eigen::MatrixXf& B, const std::string& d, const std::vector<int>* columns,
                   Eigen::Ref<Eigen::MatrixXf> out) const;
  /// The transformed, concatenated matrix of all frames, or of `columns` only.
  Eigen::MatrixXf design(const FeatureSet& X, const std::vector<int>* columns = nullptr) const;
  void fitFrames(const FeatureSet& X, const std::vector<int>* columns, const std::vector<std::string>& descriptors,
                 const std::vector<std::string>& labels, const std::vector<int>& groups);
  void fitWithWeights(const FeatureSet& X, const std::vector<int>* columns, const std::vector<std::string>& labels);
  std::map<std::string, double> chooseWeights(const FeatureSet& X, const std::vector<int>* columns,
                                              const std::vector<std::string>& labels, const std::vector<int>& groups);
  bool lateFusion() const { return !parts_.empty(); }
  void fitLateFusion(const FeatureSet& X, const std::vector<std::string>& labels, const std::vector<int>& groups);

  ClassifierParams params_;
  std::vector<std::string> descriptors_, classes_;
  std::map<std::string, learning::FeatureScaler> scalers_;  ///< covariance blocks
  learning::LinearSVM linear_;
  learning::KernelSVM kernel_;
  std::vector<std::string> notes_;
  std::map<std::string, double> weights_;  ///< per descriptor used
  std::vector<ObjectClassifier> parts_;    ///< late fusion: one per descriptor, descriptors_ order
  std::map<std::string, double> scales_;   ///< late fusion: s_d
  std::size_t grid_frames_ = 0;            ///< RBF: frames of the subsampled grid search (0 = every frame)
};

/// \brief Parses "spin=2,depth-lbp=0.5" into a weight map; each name must be one of `allowed`
/// (when not empty) and each value a finite number > 0. Throws std::invalid_argument
/// naming the bad item.
std::map<std::string, double> parseBlockWeights(const std::string& text, const std::vector<std::string>& allowed = {});
/// \brief "0.5,1,2" -> the candidate weights of automatic block weights; throws
/// std::invalid_argument naming an item that is not a finite number > 0, or an empty list.
std::vector<double> parseBlockWeightGrid(const std::string& text);
/// \brief "0,0.5,1,2" -> late fusion's candidate weights: finite numbers >= 0, at least one
/// > 0; throws std::invalid_argument naming a bad item.
std::vector<double> parseFusionWeightGrid(const std::string& text);
/// \brief "depth-gradient=1,spin=2" (the inverse of parseBlockWeights, shortest round-trip
/// numbers).
std::string formatBlockWeights(const std::map<std::string, double>& weights);

}  // namespace kdes::pipeline
