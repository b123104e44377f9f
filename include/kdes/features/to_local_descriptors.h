#pragma once
// From PCL output to the library's LocalDescriptors, so cloud descriptors feed the same EMK
// pooling as the image descriptors.
//
// Row i of `output` belongs to the keypoint whose surface pixel index is
// pixel_indices[i] (CloudKDESBase::getKeypointSurfaceIndices()). Rows holding a NaN and
// rows with no pixel (-1) are dropped. A kept keypoint's position is its pixel
// (col, row) = (idx % width, idx / width), 0-based pixel centres, the convention of the
// image descriptors' positions (a patch covering pixels c .. c + 15 sits at c + 7.5).
// The reference package stores reference pixel + 0.5, 1-based, i.e. ours + 1.5.
#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

#include <pcl/point_cloud.h>

#include "kdes/core/local_descriptors.h"

namespace kdes {

/** \brief The finite rows of a cloud descriptor's output with their pixel positions (file comment).
  * \param[in] output descriptor output, a `float histogram[N]` per row
  * \param[in] pixel_indices surface pixel index of each row, -1 for none
  * \param[in] width image (surface) width in pixels
  * \param[in] height image (surface) height in pixels
  * \throws std::invalid_argument when the sizes do not agree or the image size is not positive
  */
template <typename PointOutT>
LocalDescriptors toLocalDescriptors(const pcl::PointCloud<PointOutT>& output, const std::vector<int>& pixel_indices,
                                    int width, int height) {
  if (pixel_indices.size() != output.size())
    throw std::invalid_argument("toLocalDescriptors: " + std::to_string(output.size()) + " descriptors but " +
                                std::to_string(pixel_indices.size()) + " keypoint pixels");
  if (width < 1 || height < 1) throw std::invalid_argument("toLocalDescriptors: image size must be positive");
  constexpr int dim = static_cast<int>(sizeof(PointOutT::histogram) / sizeof(float));
  std::vector<int> keep;
  for (std::size_t i = 0; i < output.size(); ++i) {
    const int px = pixel_indices[i];
    if (px < 0 || px >= width * height) continue;
    bool finite = true;
    for (int k = 0; k < dim && finite; ++k) finite = std::isfinite(output[i].histogram[k]);
    if (finite) keep.push_back(static_cast<int>(i));
  }
  LocalDescriptors out;
  out.values.resize(dim, static_cast<Eigen::Index>(keep.size()));
  out.positions.resize(2, static_cast<Eigen::Index>(keep.size()));
  for (std::size_t j = 0; j < keep.size(); ++j) {
    const auto& h = output[keep[j]].histogram;
    for (int k = 0; k < dim; ++k) out.values(k, static_cast<Eigen::Index>(j)) = h[k];
    const int px = pixel_indices[keep[j]];
    out.positions(0, static_cast<Eigen::Index>(j)) = static_cast<float>(px % width);
    out.positions(1, static_cast<Eigen::Index>(j)) = static_cast<float>(px / width);
  }
  out.image_width = width;
  out.image_height = height;
  return out;
}

/** \brief The same, with the positions and image size from a computed feature object.
  * \param[in] output descriptor output of `feature`'s last compute()
  * \param[in] feature a SizeKDES, KPCAShape or SpinKDES after compute()
  */
template <typename PointOutT, typename FeatureT>
LocalDescriptors toLocalDescriptors(const pcl::PointCloud<PointOutT>& output, const FeatureT& feature) {
  return toLocalDescriptors(output, feature.getKeypointSurfaceIndices(), feature.getSurfaceWidth(),
                            feature.getSurfaceHeight());
}

}  // namespace kdes
