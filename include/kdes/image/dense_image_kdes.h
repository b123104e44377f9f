#pragma once
// The skeleton shared by the dense image kernel descriptors (GradientKDES, LBPKDES,
// ColorKDES): a projection, the patch grid, the mask rule and the compute() sequence.
// Each descriptor is DenseImageDescriptor<its parameters>: one class shape for all three,
// whose per-descriptor members (how the input is converted, the per-pixel attribute and
// kernel, the basis) are written in the descriptor's own source file.
//
// compute(image, mask, out), for every descriptor:
//   1. the input is converted (input_conversion.h; the derived class says which types);
//   2. patches: the centred dense grid (core/dense_grid.h) of the converted image, kept
//      by the mask rule below;
//   3. out gets the image size and the patch centres, then one column F_P = E r_P per
//      kept patch, written by the derived class (its kernel map r_P, projected by E).
//
// Mask (optional, CV_8UC1 of the input's size, non-zero = object): it selects patches,
// never changes a descriptor's value. A patch is kept when more than patch^1.5 of its
// pixels (64 of 256 for 16 x 16) are inside the mask: the rule of the package's colour
// descriptors (rgbkdes_dense / nrgbkdes_dense), whose batch driver never passes a mask.
// The package's gradient and LBP ignore masks; an empty mask keeps every patch, which is
// the package's behaviour for all three.
//
// Output: kdes::LocalDescriptors, one float column per kept patch in the reference's
// order (y fastest), position = patch centre, 0-based: (x0 + 7.5, y0 + 7.5) for 16 x 16
// (the reference stores 1-based x0 + 8.5). An image smaller than a patch gives an empty
// result with image_width/height set. When a colour crop is resized, positions and
// image_width/height refer to the RESIZED image (so EMK's spatial pyramid covers the
// same extent).
//
// compute() keeps no state between frames: one object can serve many frames and threads.
// It runs on the calling thread only (no nested OpenMP inside a frame; parallelise over
// frames) with denormals flushed to zero, and restores both on return.
#include <Eigen/Core>
#include <functional>
#include <memory>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "kdes/core/dense_grid.h"
#include "kdes/core/kpca.h"
#include "kdes/core/local_descriptors.h"
#include "kdes/image/input_conversion.h"

namespace kdes::image {

/// \brief How descriptor dimensions are weighted within a patch (gradient, LBP, normalised colour).
enum class WeightNormalization {
  Package,  ///< w / max(||w||_2, contrast), contrast = 0.8 (kdes_2.0)
  Paper,    ///< w / sqrt(sum w^2 + epsilon) (Bo, Ren, Fox)
};

/// \brief The dense patch grid, shared by all three descriptors.
struct GridParams {
  int patch_size = 16;  ///< package: 16
  int step = 8;         ///< package: 8
};

/// \brief The centred dense grid, keeping only the patches the mask rule keeps.
/// \param width, height  size of the (converted) image
/// \param grid           patch size and step
/// \param mask           empty (keep every patch) or CV_8UC1 of width x height: a patch is
///                       kept when more than patch^1.5 of its pixels are non-zero
std::vector<core::GridPatch> maskedGrid(int width, int height, const GridParams& grid, const cv::Mat& mask);

/// \brief Base of the dense image kernel descriptors: holds the projection E and runs the
/// compute() sequence of the header comment; DenseImageDescriptor supplies the input
/// conversion, the per-pixel attributes and kernel maps, and the basis.
class DenseImageKDES {
 public:
  virtual ~DenseImageKDES();

  /// \brief The projection E (dim x basisSize()) in use: learned from the basis (and cached
  /// process-wide per parameter set), or the one given to setProjection().
  const core::KernelPCAProjection& projection() const { return *projection_; }

  /// \brief Uses an explicit projection, e.g. the reference package's eigvectors; descriptors
  /// then have E.rows() dimensions and use the dense product. Not thread-safe against
  /// concurrent compute(). setParams() learns the basis' projection again.
  /// \param E  dim x basisSize(); throws std::invalid_argument for another column count
  void setProjection(const Eigen::MatrixXd& E);

  /// \brief Size N of the joint (attribute x spatial) basis: the length of a kernel map.
  virtual int basisSize() const = 0;

  /// \brief Descriptors of every kept patch of one image.
  /// \param image  the input; its accepted types are the derived class's (see its header);
  ///               other types throw std::invalid_argument naming the class and the types
  /// \param mask   empty, or CV_8UC1 of the image's size (non-zero = object): selects patches
  /// \param out    replaced: dim x patches values, patch centres, image size
  void compute(const cv::Mat& image, const cv::Mat& mask, LocalDescriptors& out) const;
  /// \brief The same, returning the descriptors.
  LocalDescriptors compute(const cv::Mat& image, const cv::Mat& mask = cv::Mat()) const;

  /// \brief The un-projected kernel maps r_P (basisSize() x patches, double precision, the
  /// patch order of compute()): what the reference calls mwkvs. For tests and analysis.
  /// \param image, mask  as for compute()
  Eigen::MatrixXd rawKernelMaps(const cv::Mat& image, const cv::Mat& mask = cv::Mat()) const;

  /// \brief Floating-point operations of compute() per frame (multiply-adds counted as 2).
  /// \param width, height  size of the input after conversion (after any resize)
  double flopsPerFrame(int width, int height) const;

 protected:
  /// \param name  the class name, used in error messages
  explicit DenseImageKDES(const char* name) : name_(name) {}
  DenseImageKDES(const DenseImageKDES&) = default;
  DenseImageKDES& operator=(const DenseImageKDES&) = default;

  /// \brief The class name given to the constructor (for error messages).
  const char* name() const { return name_; }

  /// \brief Uses the projection learned from the basis factors (kernel PCA of their Kronecker
  /// product, core::learnKernelPCAKronecker), fetched from the process-wide cache under
  /// `key` + ":d<dim>:<normalisation>" when another object learned it already.
  void learnProjection(const std::string& key, const std::function<std::vector<Eigen::MatrixXd>()>& basis_factors,
                       int dim, core::KpcaNormalization normalization);

  /// \brief The patch grid of the parameters.
  virtual const GridParams& grid() const = 0;
  /// \brief Converts and checks the input (and resizes the mask with it).
  virtual ConvertedImage convert(const cv::Mat& image, const cv::Mat& mask) const = 0;
  /// \brief Writes the descriptors of `patches` (non-empty) to `values` (dim x patches,
  /// zero on entry).
  virtual void describe(const cv::Mat& pixels, const std::vector<core::GridPatch>& patches,
                        Eigen::MatrixXf& values) const = 0;
  /// \brief The kernel maps of `patches` (non-empty) in double precision, directly from the
  /// definition (the slow reference path).
  virtual Eigen::MatrixXd kernelMaps(const cv::Mat& pixels, const std::vector<core::GridPatch>& patches) const = 0;
  /// \brief Multiply-adds of describe() for an image of width x height and its grid.
  virtual double multiplyAdds(int width, int height, const std::vector<core::GridPatch>& grid_patches) const = 0;
  /// \brief Derives from projection() whatever describe() needs (called after each change).
  virtual void planProjection() = 0;

 private:
  void useProjection(std::shared_ptr<const core::KernelPCAProjection> projection);

  std::shared_ptr<const core::KernelPCAProjection> projection_;
  const char* name_;
};

namespace detail {
/// \brief What a descriptor derives from its projection for the per-frame work (defined in the
/// descriptor's source file).
template <class Params>
struct PlanOf;
}  // namespace detail

/// \brief A dense image kernel descriptor with parameters `Params` (GradientKDESParams,
/// LBPKDESParams, ColorKDESParams): the members declared here are defined, for each
/// `Params`, in that descriptor's source file (gradient_kdes.cpp, ...), which also
/// instantiates the class; headers declare the aliases GradientKDES, LBPKDES, ColorKDES.
template <class Params>
class DenseImageDescriptor final : public DenseImageKDES {
 public:
  /// \param params  checked (std::invalid_argument); the projection is learned from the
  ///                basis, or fetched from the process-wide cache
  explicit DenseImageDescriptor(const Params& params = {});

  /// \brief The parameters in use.
  const Params& params() const { return params_; }
  /// \brief Replaces the parameters (checked first: std::invalid_argument leaves the object
  /// unchanged) and re-derives, or fetches from the cache, the learned projection.
  void setParams(const Params& params);

  int basisSize() const override;

 private:
  const GridParams& grid() const override { return params_.grid; }
  ConvertedImage convert(const cv::Mat& image, const cv::Mat& mask) const override;
  void describe(const cv::Mat& pixels, const std::vector<core::GridPatch>& patches,
                Eigen::MatrixXf& values) const override;
  Eigen::MatrixXd kernelMaps(const cv::Mat& pixels, const std::vector<core::GridPatch>& patches) const override;
  double multiplyAdds(int width, int height, const std::vector<core::GridPatch>& grid_patches) const override;
  void planProjection() override;

  Params params_;
  std::shared_ptr<const detail::PlanOf<Params>> plan_;
};

}  // namespace kdes::image
