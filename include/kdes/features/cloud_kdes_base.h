#pragma once
// Shared PCL plumbing of the cloud kernel descriptors (SizeKDES, KPCAShape, SpinKDES):
// keypoints, search surface, regions, threads and seeds. Not used directly.
//
// - Keypoints are indices_ into the input cloud. When the user sets none and the input is
//   organized, the default is the package's dense grid (cloud_grid.h) with only reference
//   pixels holding a finite point kept; an unorganized input then gets every point.
// - Neighbours always come from surface_ (the input when none is set). On an organized
//   surface a keypoint's region is the package's pixel window around its pixel (see
//   cloud_grid.h) intersected with the ball of the search radius; on an unorganized one it
//   is the ball alone (a k-d tree radius search).
// - A keypoint's pixel is its index in the surface. When input_ and surface_ differ, each
//   keypoint is looked up in the surface by its exact coordinates (the usual case, a
//   sub-cloud of the surface), else snapped to its nearest surface point. That index also
//   seeds its sampling (deriveSeed(seed, surface index)), so the three PCL ways of choosing
//   points (full cloud then subsample, sub-cloud with the full cloud as surface, full cloud
//   with setIndices) give identical outputs, for any thread count.
// - Output is indexed by position in indices_; a keypoint that cannot be described gets
//   NaN everywhere and makes output.is_dense false.
#include <pcl/features/feature.h>
#include <pcl/search/kdtree.h>

#include <cstdint>
#include <string>
#include <vector>

#include "kdes/core/region_scan.h"
#include "kdes/features/cloud_grid.h"

namespace kdes {

template <typename PointInT, typename PointOutT, typename BaseT>
class CloudKDESBase : public BaseT {
 public:
  using PointCloudIn = pcl::PointCloud<PointInT>;
  using PointCloudOut = pcl::PointCloud<PointOutT>;

  /// Threads for the keypoint loop; 0 = all cores. Results do not depend on it.
  void setNumberOfThreads(unsigned int nr_threads = 0) { threads_ = nr_threads; }
  unsigned int getNumberOfThreads() const { return threads_; }

  /// Seed of all random sampling (each keypoint draws from deriveSeed(seed, its index)).
  void setSeed(std::uint64_t seed) { seed_ = seed; }
  std::uint64_t getSeed() const { return seed_; }

  /// Dense default grid: step (package 8 px) and window (package 40 px).
  void setGridStep(int step) { grid_step_ = step; }
  int getGridStep() const { return grid_step_; }
  void setWindowSize(int window) { window_size_ = window; }
  int getWindowSize() const { return window_size_; }
  /// Off: with no indices set, every input point is a keypoint (PCL's usual default).
  void setDenseGridByDefault(bool on) { dense_grid_default_ = on; }
  bool getDenseGridByDefault() const { return dense_grid_default_; }

  /// After compute(): for each output position, the keypoint's index in the surface
  /// (its pixel, row * width + col, on an organized surface), -1 for an invalid keypoint.
  const std::vector<int>& getKeypointSurfaceIndices() const { return keypoint_surface_; }
  /// After compute(): the keypoints used (input indices), one per output position.
  const std::vector<int>& getKeypointIndices() const { return keypoint_input_; }
  /// Surface size of the last compute() (pixel grid of an organized surface).
  int getSurfaceWidth() const { return surface_width_; }
  int getSurfaceHeight() const { return surface_height_; }

 protected:
  CloudKDESBase() = default;

  /// Shared checks and keypoint set-up; derived initCompute() calls it first.
  /// `needs_neighbours`: the descriptor gathers regions from the surface.
  bool initCloudCompute(bool needs_neighbours);
  bool deinitCompute() override;

  /// Region of output position `i`: surface indices of finite points within `radius`
  /// (strictly) of the keypoint, inside the pixel window on an organized surface, in
  /// column-major pixel order (organized) or ascending index (unorganized).
  void gatherRegion(std::size_t i, double radius, std::vector<int>& region, std::vector<float>& sqr_dist) const;

  int resolvedThreads() const;
  static bool isFinite(const PointInT& p) { return std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z); }
  static void setNaN(PointOutT& p);
  /// Fails with a message naming the class when PointOutT cannot hold `dim` values.
  bool checkDimension(int dim) const;

  unsigned int threads_ = 0;
  std::uint64_t seed_ = 20111;  // any fixed value; documented in docs/cloud_descriptors.md
  int grid_step_ = 8;           // package: grid 8
  int window_size_ = 40;        // package: patchsize 40
  bool dense_grid_default_ = true;

  std::vector<int> keypoint_surface_;
  std::vector<int> keypoint_input_;
  int surface_width_ = 0, surface_height_ = 0;
  bool surface_organized_ = false;
  CloudGridWindow window_;
  core::RegionScanGrid scan_grid_;  ///< column-major surface copy (organized surface)

 private:
  bool replaced_indices_ = false;
  typename pcl::search::KdTree<PointInT>::Ptr surface_tree_;
  void resolveKeypointsInSurface();
};

}  // namespace kdes
