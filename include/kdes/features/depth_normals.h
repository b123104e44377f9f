#pragma once
// DepthNormalEstimation: surface normals of an organized cloud as the reference package
// computes them (kdes_2.0 pcnormal), as a pcl::Feature.
//
// For each pixel with a finite point p (depth z): take the pixels of the (2 w + 1)^2
// window around it (w = 5: 11 x 11) whose depth is within a band of the centre's,
// |z' - z| < 0.01 z (1 % of the depth, about 1 cm at 1 m); with at least 4 of them (the
// centre included), the normal is the eigenvector of the smallest eigenvalue of their
// centred scatter matrix and the curvature lambda_0 / (lambda_0 + lambda_1 + lambda_2)
// (PCL's surface variation). Fewer neighbours give a NaN normal.
//
// Orientation: the package makes n . p >= 0, so normals point AWAY from the sensor (along
// the viewing ray; p is the vector from the camera centre to the point). That is the
// default here (the golden Spin outputs depend on it). TowardsSensor gives PCL's
// convention (flipNormalTowardsViewpoint with the viewpoint at the origin, n . p <= 0).
//
// Only organized input is accepted; neighbours are taken from the input itself.
#include <pcl/features/feature.h>

#include <memory>

namespace kdes {

/** \brief Which way DepthNormalEstimation orients the normals. */
enum class NormalOrientation {
  AwayFromSensor,  ///< n . p >= 0 (reference package, default)
  TowardsSensor,   ///< n . p <= 0 (PCL's viewpoint convention)
};

/** \brief Normals of an organized cloud as the reference package computes them (file comment).
  * \tparam PointInT input point type (x, y, z), organized
  * \tparam PointOutT output type with normal_x, normal_y, normal_z and curvature (default pcl::Normal)
  */
template <typename PointInT, typename PointOutT = pcl::Normal>
class DepthNormalEstimation : public pcl::Feature<PointInT, PointOutT> {
 public:
  using Ptr = std::shared_ptr<DepthNormalEstimation<PointInT, PointOutT>>;
  using ConstPtr = std::shared_ptr<const DepthNormalEstimation<PointInT, PointOutT>>;
  using PointCloudOut = typename pcl::Feature<PointInT, PointOutT>::PointCloudOut;

  /** \brief Package defaults. k = 1 (as pcl::IntegralImageNormalEstimation) only satisfies
    * pcl::Feature::initCompute: the neighbours are the pixel window, never a search.
    */
  DepthNormalEstimation() {
    this->feature_name_ = "DepthNormalEstimation";
    this->k_ = 1;
  }

  /** \brief Half window w.
    * \param[in] w half width (package 5: an 11 x 11 window), >= 1
    */
  void setHalfWindow(int w) { half_window_ = w; }
  /** \brief Half window w. */
  int getHalfWindow() const { return half_window_; }
  /** \brief Relative depth band: neighbours with |z' - z| < band z.
    * \param[in] band relative band (package 0.01)
    */
  void setDepthBand(double band) { depth_band_ = band; }
  /** \brief Relative depth band. */
  double getDepthBand() const { return depth_band_; }
  /** \brief Minimum number of window points in the band, centre included.
    * \param[in] n minimum (package 4: more than 3), >= 3
    */
  void setMinNeighbours(int n) { min_neighbours_ = n; }
  /** \brief Minimum number of window points in the band. */
  int getMinNeighbours() const { return min_neighbours_; }
  /** \brief Depth quantum for the band test.
    * \param[in] q quantum in metres (default 0: off). With 0.001 the test sees
    * round(z * 1000) / 1000 in double, exactly the reference's arithmetic on millimetre
    * depth maps: depth differences of exactly 1 % of the depth are common there, and their
    * float rounding decides membership (parity tests use it; it changes a few normals).
    */
  void setDepthQuantum(double q) { depth_quantum_ = q; }
  /** \brief Depth quantum for the band test (0 = off). */
  double getDepthQuantum() const { return depth_quantum_; }
  /** \brief Orientation of the normals.
    * \param[in] o NormalOrientation::AwayFromSensor (default) or TowardsSensor
    */
  void setOrientation(NormalOrientation o) { orientation_ = o; }
  /** \brief Orientation of the normals. */
  NormalOrientation getOrientation() const { return orientation_; }
  /** \brief Threads; results do not depend on it.
    * \param[in] n number of threads, 0 = all cores (default)
    */
  void setNumberOfThreads(unsigned int n = 0) { threads_ = n; }
  /** \brief Threads (0 = all cores). */
  unsigned int getNumberOfThreads() const { return threads_; }

 protected:
  /** \brief Organized input, then pcl::Feature::initCompute(), then no separate surface and
    * valid parameters.
    */
  bool initCompute() override;
  /** \brief Computes one normal per index (called by compute() after initCompute()). */
  void computeFeature(PointCloudOut& output) override;

 private:
  int half_window_ = 5;      // package: win = 5
  double depth_band_ = 0.01;  // package: threshold = 0.01
  int min_neighbours_ = 4;   // package: sum(index) > 3
  double depth_quantum_ = 0.0;
  NormalOrientation orientation_ = NormalOrientation::AwayFromSensor;
  unsigned int threads_ = 0;
};

}  // namespace kdes

#ifdef PCL_NO_PRECOMPILE
#include "kdes/features/impl/depth_normals.hpp"
#endif
