#pragma once
// Shared PCL plumbing of the cloud kernel descriptors (SizeKDES, KPCAShape, SpinKDES):
// keypoints, search surface, regions, threads, seeds and the keypoint loop. Not used directly.
//
// - initCompute() goes through BaseT::initCompute() (pcl::Feature, or
//   pcl::FeatureFromNormals for SpinKDES): input set and not empty, surface_ defaulting to
//   the input, the search object (tree_) on the surface, radius and k not both set, normals
//   given and one per surface point. Then the shared checks here (k-nearest search is not
//   supported; a positive radius when regions are gathered; grid step and window size),
//   the keypoints, and last the descriptor's own checkParameters().
// - Keypoints are indices_ into the input cloud. When the user sets none and the input is
//   organized, the default is the package's dense grid (cloud_grid.h) with only reference
//   pixels holding a finite point kept; an unorganized input then gets every point.
// - Neighbours always come from surface_ (the input when none is set). On an organized
//   surface a keypoint's region is the package's pixel window around its pixel (see
//   cloud_grid.h) intersected with the ball of the search radius, and the search object is
//   not used; on an unorganized one it is the ball alone, a radius search of the search
//   object (setSearchMethod; by default pcl::Feature's pcl::search::KdTree).
// - Default search object: as pcl::Feature chooses it, except that an organized surface
//   gets pcl::search::OrganizedNeighbor even when the input is not (a sub-cloud of
//   keypoints), since no k-d tree is needed there. It is chosen again when the surface
//   changes between organized and unorganized; a search object set by the user is kept.
// - A keypoint's pixel is its index in the surface. When input_ and surface_ differ, each
//   keypoint is looked up in the surface by its exact coordinates (the usual case, a
//   sub-cloud of the surface), else snapped to its nearest surface point. That index also
//   seeds its sampling (deriveSeed(seed, surface index)), so the three PCL ways of choosing
//   points (full cloud then subsample, sub-cloud with the full cloud as surface, full cloud
//   with setIndices) give identical outputs, for any thread count.
// - Output is indexed by position in indices_; a keypoint that cannot be described (no
//   finite point, or the descriptor declines it) gets NaN everywhere and makes
//   output.is_dense false (describeKeypoints).
#include <pcl/features/feature.h>
#include <pcl/search/kdtree.h>
#include <pcl/search/organized.h>

#include <cstdint>
#include <string>
#include <vector>

#include "kdes/core/region_scan.h"
#include "kdes/features/cloud_grid.h"

namespace kdes {

/** \brief Base of the cloud kernel descriptors: keypoints, regions, threads, seeds and the
  * keypoint loop shared by SizeKDES, KPCAShape and SpinKDES (see the file comment).
  * \tparam PointInT input and surface point type (x, y, z)
  * \tparam PointOutT output type, a fixed `float histogram[N]` (point_types.h)
  * \tparam BaseT pcl::Feature<PointInT, PointOutT> or pcl::FeatureFromNormals<...>
  */
template <typename PointInT, typename PointOutT, typename BaseT>
class CloudKDESBase : public BaseT {
 public:
  using PointCloudIn = pcl::PointCloud<PointInT>;
  using PointCloudOut = pcl::PointCloud<PointOutT>;

  /** \brief Threads for the keypoint loop; results do not depend on it.
    * \param[in] nr_threads number of threads, 0 = all cores (default)
    */
  void setNumberOfThreads(unsigned int nr_threads = 0) { threads_ = nr_threads; }
  /** \brief Threads for the keypoint loop (0 = all cores). */
  unsigned int getNumberOfThreads() const { return threads_; }

  /** \brief Seed of all random sampling (each keypoint draws from deriveSeed(seed, its surface index)).
    * \param[in] seed any value (default 20111)
    */
  void setSeed(std::uint64_t seed) { seed_ = seed; }
  /** \brief Seed of all random sampling. */
  std::uint64_t getSeed() const { return seed_; }

  /** \brief Step of the default dense grid in pixels.
    * \param[in] step grid step (package 8), >= 1
    */
  void setGridStep(int step) { grid_step_ = step; }
  /** \brief Step of the default dense grid in pixels. */
  int getGridStep() const { return grid_step_; }
  /** \brief Pixel window of the grid and of the regions on an organized surface.
    * \param[in] window window size (package 40), >= 1
    */
  void setWindowSize(int window) { window_size_ = window; }
  /** \brief Pixel window of the grid and of the regions. */
  int getWindowSize() const { return window_size_; }
  /** \brief Whether an organized input without indices gets the dense grid as keypoints.
    * \param[in] on true (default): the dense grid; false: every input point (PCL's usual default)
    */
  void setDenseGridByDefault(bool on) { dense_grid_default_ = on; }
  /** \brief Whether an organized input without indices gets the dense grid as keypoints. */
  bool getDenseGridByDefault() const { return dense_grid_default_; }

  /** \brief Points sampled per keypoint.
    * \param[in] n at most n candidates (defaults: Size 1600, KPCA 200, Spin 256); 0 = all
    */
  void setMaxPoints(int n) { max_points_ = n; }
  /** \brief Points sampled per keypoint (0 = all candidates). */
  int getMaxPoints() const { return max_points_; }
  /** \brief Regions with fewer points give NaN (Size: Paper definition only).
    * \param[in] n minimum region size (defaults: Size 1, KPCA 5, Spin 11)
    */
  void setMinPoints(int n) { min_points_ = n; }
  /** \brief Minimum region size. */
  int getMinPoints() const { return min_points_; }

  /** \brief After compute(): for each output position, the keypoint's index in the surface
    * (its pixel, row * width + col, on an organized surface), -1 for an invalid keypoint.
    */
  const std::vector<int>& getKeypointSurfaceIndices() const { return keypoint_surface_; }
  /** \brief After compute(): the keypoints used (input indices), one per output position. */
  const std::vector<int>& getKeypointIndices() const { return keypoint_input_; }
  /** \brief Surface width of the last compute() (pixel grid of an organized surface). */
  int getSurfaceWidth() const { return surface_width_; }
  /** \brief Surface height of the last compute(). */
  int getSurfaceHeight() const { return surface_height_; }

 protected:
  /** \brief Sets feature_name_ and the descriptor's defaults.
    * \param[in] name class name (feature_name_, used in every message)
    * \param[in] search_radius default region radius in metres
    * \param[in] max_points default setMaxPoints
    * \param[in] min_points default setMinPoints
    */
  CloudKDESBase(const std::string& name, double search_radius, int max_points, int min_points)
      : max_points_(max_points), min_points_(min_points) {
    this->feature_name_ = name;
    this->search_radius_ = search_radius;
  }

  /** \brief BaseT::initCompute(), the shared checks, the keypoints, then checkParameters(). */
  bool initCompute() override;
  /** \brief Restores the default keypoints (an unset indices_) and BaseT's state. */
  bool deinitCompute() override;

  /** \brief Checks of the descriptor's own parameters, run by initCompute() after the
    * shared ones; on failure print a PCL_ERROR naming the class and return false.
    */
  virtual bool checkParameters() = 0;
  /** \brief Whether the descriptor gathers regions from the surface (gatherRegion). */
  virtual bool needsNeighbours() const { return true; }

  /** \brief The keypoint loop: calls `describe(i, s, p0, out, ws)` for every output position
    * i whose keypoint p0 is valid (s, its surface index, >= 0) with out = output[i].histogram
    * and ws a Workspace of the calling thread; a position that is invalid or for which
    * describe returns false gets NaN, and then output.is_dense = false.
    * \param[out] output the output cloud, one point per keypoint (sized by compute())
    * \param[in] chunk keypoints per dynamic-schedule chunk (speed only)
    * \param[in] describe bool(std::size_t i, int s, const PointInT& p0, float* out, Workspace& ws)
    */
  template <typename Workspace, typename Describe>
  void describeKeypoints(PointCloudOut& output, int chunk, Describe&& describe) const;

  /** \brief Region of output position `i`: surface indices of finite points within `radius`
    * (strictly) of the keypoint, inside the pixel window on an organized surface, in
    * column-major pixel order (organized) or ascending index (unorganized, from tree_).
    * \param[in] i output position
    * \param[in] radius region radius in metres
    * \param[out] region surface indices
    * \param[out] sqr_dist squared distances to the keypoint, one per region index
    */
  void gatherRegion(std::size_t i, double radius, std::vector<int>& region, std::vector<float>& sqr_dist) const;

  int resolvedThreads() const;
  static bool isFinite(const PointInT& p) { return std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z); }
  static void setNaN(PointOutT& p);
  /** \brief Fails with a message naming the class when PointOutT cannot hold `dim` values. */
  bool checkDimension(int dim) const;

  unsigned int threads_ = 0;
  std::uint64_t seed_ = 20111;  // any fixed value; documented in docs/cloud_descriptors.md
  int grid_step_ = 8;           // package: grid 8
  int window_size_ = 40;        // package: patchsize 40
  bool dense_grid_default_ = true;
  int max_points_;
  int min_points_;

  std::vector<int> keypoint_surface_;
  std::vector<int> keypoint_input_;
  int surface_width_ = 0, surface_height_ = 0;
  bool surface_organized_ = false;
  CloudGridWindow window_;
  core::RegionScanGrid scan_grid_;  ///< column-major surface copy (organized surface)

 private:
  bool replaced_indices_ = false;
  typename pcl::search::Search<PointInT>::Ptr default_tree_;  ///< tree_ when chosen by initCompute
  bool default_tree_organized_ = false;                       ///< the surface it was chosen for
  void chooseDefaultSearch();
  void resolveKeypointsInSurface();
};

}  // namespace kdes
