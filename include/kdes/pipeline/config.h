#pragma once
// Every parameter of a kdes recogniser, with the reference package's defaults, and its
// JSON form (what `--config FILE` reads and what feature stores and model files record).
//
// A config file need only hold the values it changes; unknown keys are errors (a typo
// must not silently fall back to a default). Example:
//   { "codebook": { "words": 200 }, "depth-gradient": { "dim": 100 },
//     "emk": { "size": { "gamma": 0.5 } }, "covariance": { "features": "PCN" } }
#include <cstdint>
#include <map>
#include <nlohmann/json.hpp>
#include <string>

#include "kdes/features/covariance_descriptor.h"
#include "kdes/geometry/intrinsics.h"
#include "kdes/image/color_kdes.h"
#include "kdes/image/gradient_kdes.h"
#include "kdes/image/lbp_kdes.h"
#include "kdes/pipeline/descriptor_set.h"
#include "kdes/pooling/emk.h"
#include "kdes/pooling/kmeans.h"

namespace kdes::pipeline {

/// \brief Normals for the spin descriptor.
struct NormalParams {
  std::string method = "depth";  ///< "depth": DepthNormalEstimation (package); "pcl": pcl::NormalEstimationOMP
  int half_window = 5;           ///< depth: 11 x 11 pixel window (package)
  double depth_band = 0.01;      ///< depth: neighbours within 1 % of the centre's depth (package)
  double pcl_radius = 0.02;      ///< pcl: search radius, metres
  /// depth: evaluate the 1 % band on depths rounded to this step (m); 0.001 matches the
  /// package on millimetre depth maps exactly (docs/cloud_descriptors.md).
  double depth_quantum = 0.001;
};

/// \brief SizeKDES parameters (lengths in metres). Point-cloud descriptors share the
/// package's dense grid: a reference pixel every `grid_step` px with a `window` px window.
struct SizeParams {
  bool paper_definition = false;  ///< false: package (each keypoint a reference point)
  int max_points = 1600;          ///< package: 40^2 sampled points of the cloud
  double gamma = 30.0;            ///< package kparam
  int basis_size = 100;           ///< distances linspace(0, 1, 100) m
  double basis_max = 1.0;
  int dim = 50;
  int grid_step = 8, window = 40;
};

/// \brief KPCAShape parameters (lengths in metres).
struct KPCAParams {
  double radius = 0.04;  ///< paper: 4 cm
  int max_points = 200;  ///< paper
  double gamma = 30.0;   ///< KPCAShape::kDefaultGamma, chosen by validation (docs/cloud_descriptors.md)
  int dim = 50;          ///< top 50 eigenvalues
  int grid_step = 8, window = 40;
};

/// \brief SpinKDES parameters (lengths in metres).
struct SpinParams {
  double radius = 0.05;  ///< package (paper 4 cm)
  int min_points = 11;   ///< package keeps regions with more than 10 points
  int max_points = 256;  ///< package (paper 200)
  int dim = 200;
  int grid_step = 8, window = 40;
  NormalParams normals;
};

/// \brief Covariance descriptor parameters.
struct CovarianceParams {
  std::string features = "PCIMIDNKk";  ///< letter codes (docs/covariance.md)
  CovarianceDescriptorOptions options;
};

/// \brief Codebook learning (k-means on sampled local descriptors).
struct CodebookParams {
  int words = 1000;             ///< package: 1000
  int iterations = 50;          ///< package: 50 Lloyd iterations
  int samples_per_frame = 10;   ///< package: 10
  int max_frames = 400;         ///< frames sampled to learn from (0 = all); see docs/pipeline.md
  bool kmeans_plus_plus = false;
  /// "keep": an empty word keeps its centre (package kmeans_bo); "farthest": it moves onto
  /// the farthest sample (kdes's rule until this option; docs/pipeline.md, docs/results.md).
  pooling::EmptyWordRule empty_words = pooling::EmptyWordRule::KeepCentre;
  std::uint64_t seed = 1;
};

/// \brief Describing the object only (frames::objectOnlyFrame before every descriptor): depth
/// and colour outside the mask become missing and the crop is cut to the object's box plus
/// `margin`, so a frame and a segmented point cloud of the same view (a dataset .pcd) give
/// nearly the same features. Off by default: the package describes the whole crop, background
/// included. Recorded in the configuration (key "object_only") only when enabled, so
/// stores and models made with the default keep their bytes.
struct ObjectOnlyParams {
  bool enabled = false;  ///< false: the whole crop (package)
  int margin = 8;        ///< missing pixels around the object's box (one grid step)
  int erosion = 1;       ///< boundary pixels removed from the silhouette (frames::objectOnlyFrame)
};

/// \brief Every parameter of a recogniser; its JSON form is toJson() / configFromJson().
struct PipelineConfig {
  image::GradientKDESParams depth_gradient, rgb_gradient;
  image::LBPKDESParams depth_lbp, rgb_lbp;
  image::ColorKDESParams color;
  SizeParams size;
  KPCAParams kpca;
  SpinParams spin;
  CovarianceParams covariance;
  CodebookParams codebook;
  ObjectOnlyParams object_only;  ///< describe the object only (off: the package's whole crop)
  std::map<DescriptorType, pooling::EMKParams> emk;  ///< per pooled descriptor (package gammas)
  double power = 0.3;           ///< sign(x)|x|^power before the linear SVM (package)
  geometry::Intrinsics intrinsics;
  std::uint64_t seed = 20111;   ///< descriptor sampling (size, kpca, spin)

  PipelineConfig();  ///< package defaults everywhere
};

/// \brief The full configuration as JSON (every key, the form stores and model files record).
nlohmann::json toJson(const PipelineConfig& c);
/// \brief Starts from the defaults and applies `j` (only the keys it holds).
/// \throws std::invalid_argument naming the offending key for unknown keys or values of
///         the wrong type.
PipelineConfig configFromJson(const nlohmann::json& j);
/// \brief Whether `path` names a YAML file (extension .yaml or .yml, any case).
bool isYamlPath(const std::string& path);
/// \brief Reads a config file: YAML when isYamlPath(path) (io::parseYaml: the same keys and
/// values, resolved like YAML 1.2's core schema; an empty file is the defaults), JSON
/// otherwise. Throws std::runtime_error naming the file.
PipelineConfig loadConfigFile(const std::string& path);

}  // namespace kdes::pipeline
