#pragma once
// The descriptors kdes can extract from a frame, by the names users type:
//
//   depth-gradient  GradientKDES on the depth map          (EMK-pooled, linear SVM)
//   depth-lbp       LBPKDES on the depth map                (EMK-pooled)
//   size            SizeKDES on the back-projected cloud    (EMK-pooled)
//   kpca            KPCAShape on the cloud                  (EMK-pooled)
//   spin            SpinKDES on the cloud with normals      (EMK-pooled)
//   rgb-gradient    GradientKDES on the colour crop's intensity (EMK-pooled)
//   rgb-lbp         LBPKDES on the intensity                (EMK-pooled)
//   color           ColorKDES on the colour crop            (EMK-pooled)
//   covariance      CovarianceEstimation: one log-covariance vector per object (RBF SVM)
//
// Groups: depth = depth-gradient, depth-lbp, size, kpca, spin; rgb = rgb-gradient,
// rgb-lbp, color; all = every descriptor. Lists are comma-separated ("depth,covariance").
#include <string>
#include <vector>

namespace kdes::pipeline {

/// \brief The descriptors by role (names: descriptorName()).
enum class DescriptorType { DepthGradient, DepthLBP, Size, KPCA, Spin, RGBGradient, RGBLBP, Color, Covariance };

/// \brief Every descriptor, in the canonical order above.
const std::vector<DescriptorType>& allDescriptorTypes();
/// \brief The name users type ("depth-gradient", ...).
std::string descriptorName(DescriptorType t);
/// \brief The inverse of descriptorName() (single names, no groups).
/// \throws std::invalid_argument naming the unknown name and listing the valid ones.
DescriptorType parseDescriptorName(const std::string& name);
/// \brief Comma-separated names and groups ("depth,covariance") -> unique types in
/// canonical order.
/// \throws std::invalid_argument for an unknown name or an empty list.
std::vector<DescriptorType> parseDescriptorList(const std::string& list);
/// \brief The names of `types`, comma-separated, in the given order.
std::string joinDescriptorNames(const std::vector<DescriptorType>& types);
/// \brief Descriptor names (no groups) -> the same names, unique, in canonical order.
/// \throws std::invalid_argument for an unknown name or an empty list.
std::vector<std::string> canonicalDescriptorNames(const std::vector<std::string>& names);

/// \brief EMK-pooled local descriptors (all but covariance).
bool isPooled(DescriptorType t);
/// \brief Needs the colour image (rgb-*, color; covariance only for its C/I features).
bool needsColor(DescriptorType t);
/// \brief Works on the back-projected point cloud (size, kpca, spin).
bool needsCloud(DescriptorType t);

}  // namespace kdes::pipeline
