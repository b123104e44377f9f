#pragma once
// Per-point features of the covariance descriptor (Fehr et al., ICRA 2014), computed on
// one RGB-D crop, and the feature-set codes that switch them.
//
// The 22 features, in this fixed order (index: name), grouped by code letter:
//   P  0-2   x, y, z          position, camera frame (X right, Y down, Z forward)
//   C  3-5   r, g, b          colour of the point's pixel
//   I  6-11  I, Ix, Iy, Ixx, Iyy, Ixy
//                             intensity I = (0.299 R + 0.587 G + 0.114 B) (OpenCV's grey),
//                             its 3x3 Sobel derivatives, and second derivatives by a
//                             second Sobel pass (Ixx = Sx(Sx I), Iyy = Sy(Sy I), Ixy = Sy(Sx I))
//   M  12    M                gradient magnitude sqrt(Ix^2 + Iy^2)
//   D  13-15 Dx, Dy, DM       3x3 Sobel derivatives of the depth image and their magnitude
//   N  16-18 nx, ny, nz       surface normal, oriented toward the sensor (n . p < 0)
//   K  19    K                total curvature sqrt(c1^2 + c2^2)
//   k  20-21 c1, c2           principal curvatures, c1 >= c2 >= 0 (unsigned, see below)
// A feature set is a string of these letters, read one by one; a letter may repeat (the
// paper's "PCIMIDNKk" reads as P C I M I D N K k, i.e. all 22: its "IM" and "ID" blocks
// are our I+M and D). Any other character is an error naming it.
//
// Sampling. Points are the crop pixels with a depth reading inside the object mask
// (use_mask, default; without a mask or with use_mask = false every pixel with depth).
// Pixels without depth are not points. To bound the cost, points are taken on a pixel
// lattice of step s = ceil(sqrt(n_object / max_points)) (s = 1 when max_points = 0 or
// the object is small), centred in the crop; every feature of a point is sampled at its
// own pixel.
//
// Image features use the whole colour crop (cv::Sobel, BORDER_REFLECT_101). Depth
// derivatives: at a point, the 3x3 Sobel support's pixels that have no depth or lie
// outside the object are FILLED with the point's own depth (so holes and the silhouette
// give no spurious jumps; a point with no valid neighbour gets Dx = Dy = 0).
//
// Neighbourhoods (normals and curvatures): the object points within radius_m (3D
// distance) of the point, looked up in a pixel window of half-size ceil(radius_m fx / z)
// on the organized cloud, visited with a stride so that at most (2 max_window_half + 1)^2
// pixels are tried. Normals come from PCL's normal estimator routine
// (pcl::computePointNormal: smallest eigenvector of the neighbourhood covariance; >= 3
// neighbours) flipped toward the viewpoint (0, 0, 0) (pcl::flipNormalTowardsViewpoint).
// Curvatures: pcl::PrincipalCurvaturesEstimation::computePointPrincipalCurvatures on the
// sampled neighbours' normals. PCL's pc1 >= pc2 are NOT curvatures: they are the two
// largest eigenvalues (variances, unsigned, 1/n) of the neighbours' normals projected on
// the tangent plane, pc1 along PCL's principal direction e1, pc2 along e2 = n x e1. On a
// surface with principal curvatures kappa_a, a neighbour at tangent offset t has
// projected normal ~ kappa_a t_a along e_a, so pc_a ~ kappa_a^2 sigma_a^2, sigma_a^2 the
// variance (1/n) of the neighbours' positions along e_a. We therefore define
//   c_a = sqrt(pc_a / sigma_a^2) (a = 1, 2),  c1 = max, c2 = min,  K = sqrt(c1^2 + c2^2),
// unsigned (convex and concave look alike); a sphere of radius R gives c1 = c2 = 1/R and
// K = sqrt(2)/R (tested).
//
// Units (CovarianceFeatureUnits). The raw features span metres, [0, 1] colours and Sobel
// responses in the hundreds; the log-Euclidean metric is NOT invariant to per-feature
// scaling when features correlate, and the ridge is tied to the trace, so units matter.
//   Metric (default): lengths in centimetres. x, y, z in cm; r, g, b, I in [0, 1];
//     image derivatives per cm on the surface's fronto-parallel plane: Sobel/8 per pixel
//     times fx/(100 z) (second derivatives: Sobel^2/64 times (fx/(100 z))^2), so they do
//     not change with the distance to the camera; Dx, Dy: dimensionless depth slope
//     (Sobel of depth in m)/8 * fx / z; curvatures in 1/cm. Typical variances then lie in
//     1e-3 .. 1e2.
//   Raw: what a direct port computes: x, y, z in metres; r, g, b, I in [0, 255]; Sobel
//     responses on the 0..255 intensity (unnormalised kernels); depth Sobel on
//     millimetres; curvatures in 1/m.
#include <pcl/point_cloud.h>
#include <opencv2/core.hpp>

#include <cstdint>
#include <string>
#include <vector>

#include "kdes/features/covariance_point_types.h"
#include "kdes/geometry/intrinsics.h"

namespace kdes::frames {
struct RGBDFrame;
}

namespace kdes {

/// Index of each per-point feature in CovariancePointFeatures::values.
// clang-format off
enum class CovarianceFeature : int {
  X = 0, Y, Z,                        // P
  R, G, B,                            // C
  Intensity, Ix, Iy, Ixx, Iyy, Ixy,   // I
  GradientMagnitude,                  // M
  Dx, Dy, DepthGradientMagnitude,     // D
  Nx, Ny, Nz,                         // N
  TotalCurvature,                     // K
  C1, C2,                             // k
};
// clang-format on

/// Short name of feature `index` (0..21): "x", "y", "z", "r", ..., "Ixy", "M", "Dx",
/// "Dy", "DM", "nx", "ny", "nz", "K", "c1", "c2".
const char* covarianceFeatureName(int index);

/// Which of the 22 features are used, parsed from a code string (see the file comment).
class CovarianceFeatureSet {
 public:
  /// Empty set (dimension 0).
  CovarianceFeatureSet() = default;
  /// Parses e.g. "PCN", "PCIMIDNKk". Throws std::invalid_argument naming the string, the
  /// offending character and its position for any letter other than P C I M D N K k, and
  /// for an empty string.
  static CovarianceFeatureSet parse(const std::string& codes);
  /// All 22 features ("PCIMDNKk").
  static CovarianceFeatureSet all() { return parse("PCIMDNKk"); }

  bool has(CovarianceFeature f) const { return (mask_ >> static_cast<int>(f)) & 1u; }
  int dimension() const { return static_cast<int>(indices_.size()); }
  /// Enabled feature indices in the fixed kdes order (the covariance's row order).
  const std::vector<int>& indices() const { return indices_; }
  /// Canonical code string: the letters of the enabled groups in the order P C I M D N K k.
  std::string codes() const;
  std::uint32_t mask() const { return mask_; }

  bool needsColor() const;             ///< C, I or M
  bool needsNormals() const;           ///< N, K or k
  bool needsCurvatures() const;        ///< K or k
  bool needsDepthDerivatives() const;  ///< D

  bool operator==(const CovarianceFeatureSet& o) const { return mask_ == o.mask_; }
  bool operator!=(const CovarianceFeatureSet& o) const { return mask_ != o.mask_; }

 private:
  std::uint32_t mask_ = 0;
  std::vector<int> indices_;
};

/// The 15 feature sets of our evaluation table (docs/covariance.md), as code strings.
std::vector<std::string> paperFeatureSets();

enum class CovarianceFeatureUnits {
  Metric,  ///< default: centimetres, [0, 1] colours, distance-independent derivatives
  Raw,     ///< metres, [0, 255], raw Sobel responses (a direct port)
};

struct CovariancePointFeatureOptions {
  double radius_m = 0.02;   ///< neighbourhood radius for normals and curvatures (2 cm)
  int max_window_half = 4;  ///< at most (2*4+1)^2 = 81 window pixels tried per neighbourhood
  int min_curvature_neighbours = 5;  ///< fewer sampled neighbours with normals -> NaN curvature
  int max_points = 2000;             ///< lattice sampling bound (0 = every object pixel)
  bool use_mask = true;              ///< points = mask & depth (false: every pixel with depth)
  double min_depth_m = 0.2;          ///< readings outside [min, max] are treated as missing
  double max_depth_m = 10.0;
  CovarianceFeatureUnits units = CovarianceFeatureUnits::Metric;
  int num_threads = 1;  ///< OpenMP threads for the per-point loop (0 = all); same result for any
};

/// What computeCovariancePointFeatures produced.
struct CovariancePointFeatureInfo {
  int object_pixels = 0;          ///< pixels with depth (inside the mask when used)
  int lattice_step = 1;           ///< s
  std::vector<cv::Point> pixels;  ///< crop pixel (x = column, y = row) of each output point
  std::string failure_reason;     ///< non-empty when nothing could be computed (e.g. no colour)
};

/// Computes the enabled features of `set` for the sampled object points of `frame`
/// (depth CV_16UC1 mm, colour CV_8UC3 BGR, mask CV_8UC1 0/255, top_left 0-based), in
/// `cloud` (unorganized, one point per sample; disabled features are NaN, and so are
/// features that cannot be computed at a point). Data problems (no colour for C/I/M, no
/// depth reading) leave `cloud` empty and set info.failure_reason; a malformed frame
/// (wrong types or sizes) throws std::invalid_argument naming it.
CovariancePointFeatureInfo computeCovariancePointFeatures(
    const frames::RGBDFrame& frame, const CovarianceFeatureSet& set,
    pcl::PointCloud<CovariancePointFeatures>& cloud,
    const CovariancePointFeatureOptions& options = CovariancePointFeatureOptions(),
    const geometry::Intrinsics& intrinsics = geometry::Intrinsics());

}  // namespace kdes
