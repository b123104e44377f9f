// Per-point features of the covariance descriptor; see covariance_features.h for the maths.
#include "kdes/features/covariance_features.h"

#include <omp.h>
#include <pcl/common/centroid.h>
#include <pcl/features/normal_3d.h>
#include <pcl/features/principal_curvatures.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <opencv2/imgproc.hpp>
#include <stdexcept>

#include "kdes/geometry/back_projection.h"
#include "kdes/frames/rgbd_frame.h"

namespace kdes {
namespace {

constexpr const char* kNames[kCovarianceFeatureCount] = {
    "x",   "y", "z",  "r",  "g",  "b",  "I",  "Ix", "Iy", "Ixx", "Iyy",
    "Ixy", "M", "Dx", "Dy", "DM", "nx", "ny", "nz", "K",  "c1",  "c2"};

// Feature index ranges switched by each code letter (first, one past last).
struct Group {
  char letter;
  int first, last;
};
constexpr Group kGroups[] = {{'P', 0, 3},   {'C', 3, 6},   {'I', 6, 12},  {'M', 12, 13},
                             {'D', 13, 16}, {'N', 16, 19}, {'K', 19, 20}, {'k', 20, 22}};

bool anyOf(std::uint32_t mask, int first, int last) {
  for (int i = first; i < last; ++i)
    if ((mask >> i) & 1u) return true;
  return false;
}

constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();

}  // namespace

const char* covarianceFeatureName(int index) {
  if (index < 0 || index >= kCovarianceFeatureCount)
    throw std::out_of_range("covarianceFeatureName: index " + std::to_string(index) +
                            " not in [0, 22)");
  return kNames[index];
}

CovarianceFeatureSet CovarianceFeatureSet::parse(const std::string& codes) {
  if (codes.empty())
    throw std::invalid_argument(
        "covariance feature set: empty code string (use letters P C I M D N K k)");
  CovarianceFeatureSet s;
  for (std::size_t pos = 0; pos < codes.size(); ++pos) {
    const char c = codes[pos];
    const Group* g = nullptr;
    for (const Group& cand : kGroups)
      if (cand.letter == c) g = &cand;
    if (!g)
      throw std::invalid_argument(
          "covariance feature set \"" + codes + "\": unknown letter '" + std::string(1, c) +
          "' at position " + std::to_string(pos) +
          " (known: P xyz, C rgb, I intensity+derivatives, M gradient magnitude, "
          "D depth derivatives, N normal, K total curvature, k principal curvatures)");
    for (int i = g->first; i < g->last; ++i) s.mask_ |= 1u << i;
  }
  for (int i = 0; i < kCovarianceFeatureCount; ++i)
    if ((s.mask_ >> i) & 1u) s.indices_.push_back(i);
  return s;
}

std::string CovarianceFeatureSet::codes() const {
  std::string out;
  for (const Group& g : kGroups)
    if (anyOf(mask_, g.first, g.last)) out += g.letter;
  return out;
}

bool CovarianceFeatureSet::needsColor() const { return anyOf(mask_, 3, 13); }
bool CovarianceFeatureSet::needsNormals() const { return anyOf(mask_, 16, 22); }
bool CovarianceFeatureSet::needsCurvatures() const { return anyOf(mask_, 19, 22); }
bool CovarianceFeatureSet::needsDepthDerivatives() const { return anyOf(mask_, 13, 16); }

std::vector<std::string> paperFeatureSets() {
  return {"P",   "PC",   "PN",    "PCN",  "PNK",     "PNKk",     "PCNK",     "PCNKk",
          "PCI", "PCIM", "PCIMD", "PCDN", "PCIMIDN", "PCIMIDNK", "PCIMIDNKk"};
}

namespace {

constexpr int kMinWindowNeighbours = 9;

void gatherWindow(const pcl::PointCloud<pcl::PointXYZRGB>& cloud,
                  const std::vector<std::uint8_t>& valid, int row, int col, int h, int t, float r2,
                  pcl::Indices& out);

// Pixel-window neighbourhood on the organized cloud: candidates (r + i t, c + j t) with
// |i t|, |j t| <= h, kept when `valid` and within `radius` in 3D. `lattice` > 1 restricts
// the candidates to the sampling lattice (t a multiple of it, origin on the lattice).
void windowNeighbours(const pcl::PointCloud<pcl::PointXYZRGB>& cloud,
                      const std::vector<std::uint8_t>& valid, int row, int col, double fx,
                      double radius, int max_half, int lattice, pcl::Indices& out) {
  const pcl::PointXYZRGB& p = cloud.points[static_cast<std::size_t>(row) * cloud.width + col];
  const int h = static_cast<int>(std::ceil(radius * fx / p.z));
  int t = std::max(1, (h + max_half - 1) / max_half);
  t = ((t + lattice - 1) / lattice) * lattice;
  const float r2 = static_cast<float>(radius * radius);
  for (;;) {
    gatherWindow(cloud, valid, row, col, h, t, r2, out);
    // Small or thin objects: a strided window may miss most of them; then take every
    // lattice pixel of the window (the window is small in that case anyway).
    if (static_cast<int>(out.size()) >= kMinWindowNeighbours || t == lattice) break;
    t = lattice;
  }
}

void gatherWindow(const pcl::PointCloud<pcl::PointXYZRGB>& cloud,
                  const std::vector<std::uint8_t>& valid, int row, int col, int h, int t, float r2,
                  pcl::Indices& out) {
  out.clear();
  const int W = static_cast<int>(cloud.width), H = static_cast<int>(cloud.height);
  const pcl::PointXYZRGB& p = cloud.points[static_cast<std::size_t>(row) * W + col];
  const int n = h / t;
  for (int i = -n; i <= n; ++i) {
    const int rr = row + i * t;
    if (rr < 0 || rr >= H) continue;
    for (int j = -n; j <= n; ++j) {
      const int cc = col + j * t;
      if (cc < 0 || cc >= W) continue;
      const std::size_t k = static_cast<std::size_t>(rr) * W + cc;
      if (!valid[k]) continue;
      const pcl::PointXYZRGB& q = cloud.points[k];
      const float dx = q.x - p.x, dy = q.y - p.y, dz = q.z - p.z;
      if (dx * dx + dy * dy + dz * dz <= r2) out.push_back(static_cast<int>(k));
    }
  }
}

// 3x3 Sobel of depth (metres) at (row, col), missing / non-object pixels filled with the
// centre depth. Returns the responses divided by 8 (per pixel).
void maskedDepthSobel(const cv::Mat& depth, const std::vector<std::uint8_t>& valid, int row,
                      int col, double& dx, double& dy) {
  const int W = depth.cols, H = depth.rows;
  const double zc = depth.at<std::uint16_t>(row, col) * 1e-3;
  double v[3][3];
  for (int i = -1; i <= 1; ++i)
    for (int j = -1; j <= 1; ++j) {
      const int rr = row + i, cc = col + j;
      const bool ok =
          rr >= 0 && rr < H && cc >= 0 && cc < W && valid[static_cast<std::size_t>(rr) * W + cc];
      v[i + 1][j + 1] = ok ? depth.at<std::uint16_t>(rr, cc) * 1e-3 : zc;
    }
  dx = ((v[0][2] + 2 * v[1][2] + v[2][2]) - (v[0][0] + 2 * v[1][0] + v[2][0])) / 8.0;
  dy = ((v[2][0] + 2 * v[2][1] + v[2][2]) - (v[0][0] + 2 * v[0][1] + v[0][2])) / 8.0;
}

struct Workspace {
  pcl::PointCloud<pcl::PointXYZRGB> cloud;
  pcl::PointCloud<pcl::Normal> normals;
  std::vector<std::uint8_t> valid, has_normal;
  cv::Mat gray8, gray, ix, iy, ixx, iyy, ixy;
};

Workspace& workspace() {
  thread_local Workspace ws;
  return ws;
}

}  // namespace

CovariancePointFeatureInfo computeCovariancePointFeatures(
    const frames::RGBDFrame& frame, const CovarianceFeatureSet& set,
    pcl::PointCloud<CovariancePointFeatures>& out, const CovariancePointFeatureOptions& options,
    const geometry::Intrinsics& intrinsics) {
  CovariancePointFeatureInfo info;
  out.clear();
  out.is_dense = false;
  const cv::Mat& depth = frame.depth;
  if (depth.empty() || depth.type() != CV_16UC1)
    throw std::invalid_argument(
        "computeCovariancePointFeatures: frame depth must be a non-empty CV_16UC1 (mm) image");
  if (!frame.mask.empty() && (frame.mask.type() != CV_8UC1 || frame.mask.size() != depth.size()))
    throw std::invalid_argument(
        "computeCovariancePointFeatures: frame mask must be CV_8UC1 of the depth's size");
  if (!frame.color.empty() && (frame.color.type() != CV_8UC3 || frame.color.size() != depth.size()))
    throw std::invalid_argument(
        "computeCovariancePointFeatures: frame colour must be CV_8UC3 (BGR) of the depth's size");
  if (!(options.radius_m > 0) || options.max_window_half < 1 || options.max_points < 0)
    throw std::invalid_argument(
        "computeCovariancePointFeatures: radius_m must be > 0, max_window_half >= 1, "
        "max_points >= 0");
  if (set.dimension() == 0) {
    info.failure_reason = "empty feature set";
    return info;
  }
  if (set.needsColor() && frame.color.empty()) {
    info.failure_reason =
        "feature set \"" + set.codes() + "\" needs colour (C, I or M) but the frame has none";
    return info;
  }
  const bool metric = options.units == CovarianceFeatureUnits::Metric;
  const double fx = intrinsics.fx;

  // Large scratch buffers live in a per-thread workspace: allocating them afresh for
  // every frame costs more in page faults than the features themselves (measured: 3x on
  // a 202 x 276 crop). They hold no state between calls that affects results.
  Workspace& ws = workspace();
  // Organized cloud of the crop (all pixels with depth; the mask is applied below).
  pcl::PointCloud<pcl::PointXYZRGB>& cloud = ws.cloud;
  geometry::BackProjectionOptions bp;
  bp.apply_mask = false;
  bp.min_depth_m = options.min_depth_m;
  bp.max_depth_m = options.max_depth_m;
  geometry::backProject(depth, frame.top_left, intrinsics, cloud, frame.color, cv::Mat(), bp);
  const int W = depth.cols, H = depth.rows;
  const bool use_mask = options.use_mask && !frame.mask.empty();
  std::vector<std::uint8_t>& valid = ws.valid;
  valid.assign(static_cast<std::size_t>(W) * H, 0);
  for (int r = 0; r < H; ++r) {
    const std::uint8_t* m = use_mask ? frame.mask.ptr<std::uint8_t>(r) : nullptr;
    for (int c = 0; c < W; ++c) {
      const std::size_t k = static_cast<std::size_t>(r) * W + c;
      if (std::isfinite(cloud.points[k].z) && (!m || m[c] != 0)) {
        valid[k] = 1;
        ++info.object_pixels;
      }
    }
  }
  if (info.object_pixels == 0) {
    info.failure_reason = use_mask ? "no pixel with a depth reading inside the object mask"
                                   : "no pixel with a depth reading";
    return info;
  }

  // Sampling lattice, centred in the crop.
  int s = 1;
  if (options.max_points > 0 && info.object_pixels > options.max_points)
    s = static_cast<int>(
        std::ceil(std::sqrt(static_cast<double>(info.object_pixels) / options.max_points) - 1e-12));
  info.lattice_step = s;
  const int r0 = ((H - 1) % s) / 2, c0 = ((W - 1) % s) / 2;
  std::vector<int> samples;  // linear pixel indices
  for (int r = r0; r < H; r += s)
    for (int c = c0; c < W; c += s)
      if (valid[static_cast<std::size_t>(r) * W + c]) samples.push_back(r * W + c);

  // Image features on the whole crop.
  const bool need_i = set.has(CovarianceFeature::Intensity);
  const bool need_grad = need_i || set.has(CovarianceFeature::GradientMagnitude);
  cv::Mat &gray = ws.gray, &ix = ws.ix, &iy = ws.iy, &ixx = ws.ixx, &iyy = ws.iyy, &ixy = ws.ixy;
  if (need_grad) {
    cv::Mat& g8 = ws.gray8;
    cv::cvtColor(frame.color, g8, cv::COLOR_BGR2GRAY);
    g8.convertTo(gray, CV_32F, 1.0 / 255.0);
    cv::Sobel(gray, ix, CV_32F, 1, 0, 3, 1.0 / 8.0);
    cv::Sobel(gray, iy, CV_32F, 0, 1, 3, 1.0 / 8.0);
    if (need_i) {
      cv::Sobel(ix, ixx, CV_32F, 1, 0, 3, 1.0 / 8.0);
      cv::Sobel(iy, iyy, CV_32F, 0, 1, 3, 1.0 / 8.0);
      cv::Sobel(ix, ixy, CV_32F, 0, 1, 3, 1.0 / 8.0);
    }
  }

  const int n = static_cast<int>(samples.size());
  out.points.resize(static_cast<std::size_t>(n));
  out.width = static_cast<std::uint32_t>(n);
  out.height = 1;
  info.pixels.resize(static_cast<std::size_t>(n));

  const bool need_normals = set.needsNormals();
  const bool need_curv = set.needsCurvatures();
  pcl::PointCloud<pcl::Normal>& normals = ws.normals;
  if (need_normals) {
    pcl::Normal nan_normal;
    nan_normal.normal_x = nan_normal.normal_y = nan_normal.normal_z = nan_normal.curvature = kNaN;
    normals.points.assign(cloud.points.size(), nan_normal);
    normals.width = cloud.width;
    normals.height = cloud.height;
  }
  std::vector<std::uint8_t>& has_normal = ws.has_normal;
  has_normal.assign(need_curv ? valid.size() : 0, 0);
  const int threads = options.num_threads > 0 ? options.num_threads : omp_get_max_threads();

  // Pass 1: everything but curvatures (those need the neighbours' normals).
#pragma omp parallel num_threads(threads)
  {
    pcl::Indices nbrs;
#pragma omp for schedule(static)
    for (int i = 0; i < n; ++i) {
      const int k = samples[static_cast<std::size_t>(i)];
      const int row = k / W, col = k % W;
      const pcl::PointXYZRGB& p = cloud.points[static_cast<std::size_t>(k)];
      CovariancePointFeatures& o = out.points[static_cast<std::size_t>(i)];
      info.pixels[static_cast<std::size_t>(i)] = cv::Point(col, row);
      o.x = p.x;
      o.y = p.y;
      o.z = p.z;
      o.data[3] = 1.0f;
      std::fill(std::begin(o.values), std::end(o.values), kNaN);
      float* v = o.values;
      const double len = metric ? 100.0 : 1.0;  // cm or m
      if (set.has(CovarianceFeature::X)) {
        v[0] = static_cast<float>(p.x * len);
        v[1] = static_cast<float>(p.y * len);
        v[2] = static_cast<float>(p.z * len);
      }
      if (set.has(CovarianceFeature::R)) {
        const float cs = metric ? 1.0f / 255.0f : 1.0f;
        v[3] = p.r * cs;
        v[4] = p.g * cs;
        v[5] = p.b * cs;
      }
      // Image derivatives: per cm on the fronto-parallel plane (metric) or raw Sobel on 0..255.
      const double g1 = metric ? fx / (100.0 * p.z) : 255.0 * 8.0;
      const double g2 = metric ? g1 * g1 : 255.0 * 64.0;
      if (need_grad) {
        const double gx = ix.at<float>(row, col) * g1, gy = iy.at<float>(row, col) * g1;
        if (need_i) {
          v[6] = gray.at<float>(row, col) * (metric ? 1.0f : 255.0f);
          v[7] = static_cast<float>(gx);
          v[8] = static_cast<float>(gy);
          v[9] = static_cast<float>(ixx.at<float>(row, col) * g2);
          v[10] = static_cast<float>(iyy.at<float>(row, col) * g2);
          v[11] = static_cast<float>(ixy.at<float>(row, col) * g2);
        }
        if (set.has(CovarianceFeature::GradientMagnitude))
          v[12] = static_cast<float>(std::hypot(gx, gy));
      }
      if (set.needsDepthDerivatives()) {
        double dx, dy;
        maskedDepthSobel(depth, valid, row, col, dx, dy);
        const double gd = metric ? fx / p.z : 8000.0;  // slope, or raw Sobel on mm
        v[13] = static_cast<float>(dx * gd);
        v[14] = static_cast<float>(dy * gd);
        v[15] = static_cast<float>(std::hypot(dx, dy) * gd);
      }
      if (need_normals) {
        windowNeighbours(cloud, valid, row, col, fx, options.radius_m, options.max_window_half, 1,
                         nbrs);
        Eigen::Vector4f plane;
        float curvature = kNaN;
        if (nbrs.size() >= 3 && pcl::computePointNormal(cloud, nbrs, plane, curvature) &&
            plane.head<3>().allFinite()) {
          pcl::flipNormalTowardsViewpoint(p, 0.0f, 0.0f, 0.0f, plane);
          pcl::Normal& nn = normals.points[static_cast<std::size_t>(k)];
          nn.normal_x = plane[0];
          nn.normal_y = plane[1];
          nn.normal_z = plane[2];
          nn.curvature = curvature;
          if (need_curv) has_normal[static_cast<std::size_t>(k)] = 1;
          if (set.has(CovarianceFeature::Nx)) {
            v[16] = plane[0];
            v[17] = plane[1];
            v[18] = plane[2];
          }
        }
      }
    }
  }

  // Pass 2: principal curvatures from the sampled neighbours' normals.
  if (need_curv) {
#pragma omp parallel num_threads(threads)
    {
      pcl::PrincipalCurvaturesEstimation<pcl::PointXYZRGB, pcl::Normal, pcl::PrincipalCurvatures>
          pce;
      pcl::Indices nbrs;
      const double inv_len = metric ? 0.01 : 1.0;  // 1/cm or 1/m
#pragma omp for schedule(static)
      for (int i = 0; i < n; ++i) {
        const int k = samples[static_cast<std::size_t>(i)];
        if (!has_normal[static_cast<std::size_t>(k)]) continue;
        const int row = k / W, col = k % W;
        windowNeighbours(cloud, has_normal, row, col, fx, options.radius_m, options.max_window_half,
                         s, nbrs);
        if (static_cast<int>(nbrs.size()) < options.min_curvature_neighbours) continue;
        float pcx, pcy, pcz, pc1, pc2;
        pce.computePointPrincipalCurvatures(normals, k, nbrs, pcx, pcy, pcz, pc1, pc2);
        const Eigen::Vector3d nrm(normals.points[static_cast<std::size_t>(k)].normal_x,
                                  normals.points[static_cast<std::size_t>(k)].normal_y,
                                  normals.points[static_cast<std::size_t>(k)].normal_z);
        // A flat neighbourhood (pc1 = 0) has no principal direction: any tangent one will do.
        Eigen::Vector3d e1(pcx, pcy, pcz);
        if (!e1.allFinite() || !(pc1 > 0) || e1.squaredNorm() < 0.5) e1 = nrm.unitOrthogonal();
        e1 = (e1 - e1.dot(nrm) * nrm).normalized();
        const Eigen::Vector3d e2 = nrm.cross(e1).normalized();
        // Variances (1/n, as PCL's pc) of the neighbours' positions along e1 and e2.
        double m1 = 0, m2 = 0, q1 = 0, q2 = 0;
        for (int j : nbrs) {
          const Eigen::Vector3d q =
              cloud.points[static_cast<std::size_t>(j)].getVector3fMap().cast<double>();
          const double a = q.dot(e1), b = q.dot(e2);
          m1 += a;
          m2 += b;
          q1 += a * a;
          q2 += b * b;
        }
        const double cnt = static_cast<double>(nbrs.size());
        m1 /= cnt;
        m2 /= cnt;
        const double s1 = q1 / cnt - m1 * m1, s2 = q2 / cnt - m2 * m2;
        constexpr double kMinVar = 1e-10;  // (0.01 mm)^2: a degenerate (collinear) neighbourhood
        if (!(s1 > kMinVar) || !(s2 > kMinVar) || !std::isfinite(pc1) || !std::isfinite(pc2) ||
            !nrm.allFinite())
          continue;
        const double ca = std::sqrt(std::max(0.0, static_cast<double>(pc1)) / s1);
        const double cb = std::sqrt(std::max(0.0, static_cast<double>(pc2)) / s2);
        const double c1 = std::max(ca, cb) * inv_len, c2 = std::min(ca, cb) * inv_len;
        float* v = out.points[static_cast<std::size_t>(i)].values;
        if (set.has(CovarianceFeature::TotalCurvature))
          v[19] = static_cast<float>(std::hypot(c1, c2));
        if (set.has(CovarianceFeature::C1)) {
          v[20] = static_cast<float>(c1);
          v[21] = static_cast<float>(c2);
        }
      }
    }
  }
  return info;
}

}  // namespace kdes
