#pragma once
// The kernel-PCA projection parameters of the descriptors whose kernel map is projected on
// the top eigenvectors of a basis Gram matrix (SizeKDES, SpinKDES): output dimension,
// normalisation of the learned projection, or a projection given by the user (e.g. the
// reference package's). Each descriptor learns and caches its own projection().
#include <memory>

#include "kdes/core/kpca.h"

namespace kdes {

/** \brief Dimension, normalisation and user projection of a kernel-PCA-projected descriptor. */
class KernelPCAProjected {
 public:
  /** \brief Output dimension (kernel-PCA components).
    * \param[in] dim must equal the output point type's size (checked in initCompute)
    */
  void setDimension(int dim) { dim_ = dim; }
  /** \brief Output dimension. */
  int getDimension() const { return dim_; }
  /** \brief Normalisation of the learned kernel-PCA projection.
    * \param[in] n core::KpcaNormalization::Package (default) or Paper
    */
  void setNormalization(core::KpcaNormalization n) { normalization_ = n; }
  /** \brief Normalisation of the learned kernel-PCA projection. */
  core::KpcaNormalization getNormalization() const { return normalization_; }
  /** \brief Use this projection instead of the learned one, e.g. the reference's.
    * \param[in] p dimension x basis-size projection; null = learn it (default)
    */
  void setProjection(std::shared_ptr<const core::KernelPCAProjection> p) { projection_ = std::move(p); }
  /** \brief The projection set by setProjection (null when learned). */
  const std::shared_ptr<const core::KernelPCAProjection>& getProjection() const { return projection_; }

 protected:
  /** \param[in] dim default output dimension */
  explicit KernelPCAProjected(int dim) : dim_(dim) {}

  int dim_;
  core::KpcaNormalization normalization_ = core::KpcaNormalization::Package;
  std::shared_ptr<const core::KernelPCAProjection> projection_;
};

}  // namespace kdes
