#pragma once
#include <omp.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <unordered_map>

#include "kdes/features/cloud_kdes_base.h"

namespace kdes {

template <typename PointInT, typename PointOutT, typename BaseT>
void CloudKDESBase<PointInT, PointOutT, BaseT>::chooseDefaultSearch() {
  const auto surface = this->surface_ ? this->surface_ : this->input_;
  if (!surface) return;
  const bool organized = surface->isOrganized();
  // Keep the user's search object, and a default one that still fits the surface.
  if (this->tree_ && (this->tree_ != default_tree_ || organized == default_tree_organized_)) return;
  this->tree_.reset();
  default_tree_.reset();
  // pcl::Feature would build a k-d tree over an organized surface whose input is not
  // organized; regions on an organized surface never search (pixel window).
  if (organized) {
    this->tree_.reset(new pcl::search::OrganizedNeighbor<PointInT>());
    default_tree_ = this->tree_;
    default_tree_organized_ = true;
  }
}

template <typename PointInT, typename PointOutT, typename BaseT>
bool CloudKDESBase<PointInT, PointOutT, BaseT>::initCompute() {
  keypoint_surface_.clear();
  keypoint_input_.clear();
  chooseDefaultSearch();
  const bool pcl_default_tree = !this->tree_;
  // pcl::Feature (and FeatureFromNormals): input, empty input, surface_, tree_ on the
  // surface, radius / k, normals. On failure it has already called deinitCompute().
  if (!BaseT::initCompute()) return false;
  if (pcl_default_tree) {
    default_tree_ = this->tree_;
    default_tree_organized_ = this->surface_->isOrganized();
  }
  const std::string& name = this->getClassName();
  const bool needs_neighbours = needsNeighbours();
  bool ok = true;
  if (this->k_ != 0) {
    PCL_ERROR("[kdes::%s::initCompute] k-nearest search is not supported; use setRadiusSearch.\n", name.c_str());
    ok = false;
  } else if (needs_neighbours && !(this->search_radius_ > 0)) {
    PCL_ERROR("[kdes::%s::initCompute] search radius must be positive (got %f).\n", name.c_str(),
              this->search_radius_);
    ok = false;
  } else if (grid_step_ < 1 || window_size_ < 1) {
    PCL_ERROR("[kdes::%s::initCompute] grid step and window size must be positive.\n", name.c_str());
    ok = false;
  } else if (max_points_ < 0) {
    PCL_ERROR("[kdes::%s::initCompute] max points must be >= 0 (0 = all).\n", name.c_str());
    ok = false;
  }
  if (!ok) {
    BaseT::deinitCompute();
    return false;
  }
  surface_organized_ = this->surface_->isOrganized();
  surface_width_ = static_cast<int>(this->surface_->width);
  surface_height_ = static_cast<int>(this->surface_->height);
  window_ = CloudGridWindow::forSize(window_size_);

  // Default keypoints: the dense grid of an organized input, valid reference pixels only.
  replaced_indices_ = false;
  if (this->fake_indices_ && dense_grid_default_ && this->input_->isOrganized()) {
    auto grid = std::make_shared<pcl::Indices>();
    for (int idx : denseCloudGrid(static_cast<int>(this->input_->width), static_cast<int>(this->input_->height),
                                  grid_step_, window_size_))
      if (isFinite((*this->input_)[idx])) grid->push_back(idx);
    this->indices_ = grid;
    replaced_indices_ = true;
  }
  keypoint_input_.assign(this->indices_->begin(), this->indices_->end());
  resolveKeypointsInSurface();
  if (needs_neighbours && surface_organized_) {
    // Column-major copy of the surface for the region scan (a window column contiguous).
    const auto& surf = *this->surface_;
    const std::size_t W = static_cast<std::size_t>(surface_width_), H = static_cast<std::size_t>(surface_height_);
    scan_grid_.width = surface_width_;
    scan_grid_.height = surface_height_;
    scan_grid_.x.resize(W * H);
    scan_grid_.y.resize(W * H);
    scan_grid_.z.resize(W * H);
    for (std::size_t r = 0; r < H; ++r)
      for (std::size_t c = 0; c < W; ++c) {
        const PointInT& q = surf[r * W + c];
        scan_grid_.x[c * H + r] = q.x;
        scan_grid_.y[c * H + r] = q.y;
        scan_grid_.z[c * H + r] = q.z;
      }
  }
  if (!checkParameters()) {
    deinitCompute();
    return false;
  }
  return true;
}

template <typename PointInT, typename PointOutT, typename BaseT>
void CloudKDESBase<PointInT, PointOutT, BaseT>::resolveKeypointsInSurface() {
  const auto& in = *this->input_;
  const auto& surf = *this->surface_;
  keypoint_surface_.assign(keypoint_input_.size(), -1);
  if (this->input_ == this->surface_) {
    for (std::size_t i = 0; i < keypoint_input_.size(); ++i)
      if (isFinite(in[keypoint_input_[i]])) keypoint_surface_[i] = keypoint_input_[i];
    return;
  }
  // Exact lookup by coordinates (a sub-cloud copies its points bit for bit).
  struct Key {
    std::uint32_t x, y, z;
    bool operator==(const Key& o) const { return x == o.x && y == o.y && z == o.z; }
  };
  struct KeyHash {
    std::size_t operator()(const Key& k) const {
      return (static_cast<std::size_t>(k.x) * 0x9E3779B97F4A7C15ULL) ^ (static_cast<std::size_t>(k.y) * 0xC2B2AE3D27D4EB4FULL) ^
             (static_cast<std::size_t>(k.z) * 0x165667B19E3779F9ULL);
    }
  };
  auto key = [](const PointInT& p) {
    Key k;
    std::memcpy(&k.x, &p.x, 4);
    std::memcpy(&k.y, &p.y, 4);
    std::memcpy(&k.z, &p.z, 4);
    return k;
  };
  std::unordered_map<Key, int, KeyHash> where;
  where.reserve(surf.size());
  for (std::size_t s = 0; s < surf.size(); ++s)
    if (isFinite(surf[s])) where.emplace(key(surf[s]), static_cast<int>(s));  // first occurrence wins
  typename pcl::search::KdTree<PointInT>::Ptr nearest;
  for (std::size_t i = 0; i < keypoint_input_.size(); ++i) {
    const PointInT& p = in[keypoint_input_[i]];
    if (!isFinite(p)) continue;
    auto it = where.find(key(p));
    if (it != where.end()) {
      keypoint_surface_[i] = it->second;
      continue;
    }
    if (where.empty()) continue;
    if (!nearest) {
      nearest.reset(new pcl::search::KdTree<PointInT>(true));
      nearest->setInputCloud(this->surface_);
    }
    pcl::Indices k_idx(1);
    std::vector<float> k_d(1);
    if (nearest->nearestKSearch(p, 1, k_idx, k_d) == 1) keypoint_surface_[i] = k_idx[0];
  }
}

template <typename PointInT, typename PointOutT, typename BaseT>
bool CloudKDESBase<PointInT, PointOutT, BaseT>::deinitCompute() {
  if (replaced_indices_) {
    this->indices_.reset();  // the next initCompute builds the default again
    this->fake_indices_ = true;
    replaced_indices_ = false;
  }
  return BaseT::deinitCompute();
}

template <typename PointInT, typename PointOutT, typename BaseT>
void CloudKDESBase<PointInT, PointOutT, BaseT>::gatherRegion(std::size_t i, double radius, std::vector<int>& region,
                                                             std::vector<float>& sqr_dist) const {
  region.clear();
  sqr_dist.clear();
  const PointInT& p0 = (*this->input_)[keypoint_input_[i]];
  const float r2 = static_cast<float>(radius * radius);
  if (surface_organized_) {
    const double rad = radius;
    const int s = keypoint_surface_[i];
    if (s < 0) return;
    const int W = surface_width_, H = surface_height_;
    const int c0 = s % W, r0 = s / W;
    const int cmin = std::max(0, c0 - window_.before), cmax = std::min(W - 1, c0 + window_.after);
    const int rmin = std::max(0, r0 - window_.before), rmax = std::min(H - 1, r0 + window_.after);
    // Membership is sqrt(d2) < rad in double, as the reference (the boundary decides it).
    // The scan runs on the column-major copy of the surface (core/region_scan.h,
    // vectorised, same membership and distances).
    const double c0d[3] = {p0.x, p0.y, p0.z};
    core::scanRegion(scan_grid_, c0d, rad, cmin, cmax, rmin, rmax, region, sqr_dist);
    return;
  }
  pcl::Indices idx;
  std::vector<float> d2;
  this->tree_->radiusSearch(p0, radius, idx, d2);
  std::vector<std::pair<int, float>> pairs;
  pairs.reserve(idx.size());
  for (std::size_t k = 0; k < idx.size(); ++k)
    if (d2[k] < r2) pairs.emplace_back(idx[k], d2[k]);
  std::sort(pairs.begin(), pairs.end());
  for (const auto& pr : pairs) {
    region.push_back(pr.first);
    sqr_dist.push_back(pr.second);
  }
}

template <typename PointInT, typename PointOutT, typename BaseT>
template <typename Workspace, typename Describe>
void CloudKDESBase<PointInT, PointOutT, BaseT>::describeKeypoints(PointCloudOut& output, int chunk,
                                                                  Describe&& describe) const {
  const auto& in = *this->input_;
  const std::size_t K = keypoint_input_.size();
  std::vector<char> described(K, 0);
#pragma omp parallel num_threads(resolvedThreads())
  {
    Workspace ws;
#pragma omp for schedule(dynamic, chunk)
    for (std::ptrdiff_t ii = 0; ii < static_cast<std::ptrdiff_t>(K); ++ii) {
      const std::size_t i = static_cast<std::size_t>(ii);
      const int s = keypoint_surface_[i];  // >= 0 only for a finite keypoint found in the surface
      if (s < 0) continue;
      described[i] = describe(i, s, in[keypoint_input_[i]], output[i].histogram, ws) ? 1 : 0;
    }
  }
  output.is_dense = true;
  for (std::size_t i = 0; i < K; ++i)
    if (!described[i]) {
      setNaN(output[i]);
      output.is_dense = false;
    }
}

template <typename PointInT, typename PointOutT, typename BaseT>
int CloudKDESBase<PointInT, PointOutT, BaseT>::resolvedThreads() const {
  return threads_ == 0 ? omp_get_num_procs() : static_cast<int>(threads_);
}

template <typename PointInT, typename PointOutT, typename BaseT>
void CloudKDESBase<PointInT, PointOutT, BaseT>::setNaN(PointOutT& p) {
  for (float& v : p.histogram) v = std::numeric_limits<float>::quiet_NaN();
}

template <typename PointInT, typename PointOutT, typename BaseT>
bool CloudKDESBase<PointInT, PointOutT, BaseT>::checkDimension(int dim) const {
  constexpr int n = static_cast<int>(sizeof(PointOutT::histogram) / sizeof(float));
  if (dim != n) {
    PCL_ERROR("[kdes::%s::initCompute] configured dimension %d does not match the output point type's %d values.\n",
              this->getClassName().c_str(), dim, n);
    return false;
  }
  return true;
}

}  // namespace kdes
