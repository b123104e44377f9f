#pragma once
// From a frame to features: every chosen descriptor of one frame (LocalExtractor), EMK
// pooling of the local ones into object-level vectors (FeatureExtractor), and learning
// the codebooks those need from a seeded sample of frames (learnCodebooks).
//
// Per frame: the depth map feeds depth-gradient and depth-lbp; the back-projected
// organized cloud of the whole crop (metres, NaN where no reading, as the reference
// package uses it) feeds size, kpca and spin (spin with normals from the configured
// estimator); the colour crop feeds rgb-gradient, rgb-lbp and color; covariance uses the
// frame itself (mask, colour, depth). With `object_only` enabled, the frame is first
// reduced to the object (frames::objectOnlyFrame: background depth and colour missing,
// the crop cut to the object's box), as a frame projected from a segmented cloud is.
// Every step is deterministic; objects are safe to share between threads (compute()
// keeps no state).
#include <map>
#include <memory>
#include <string>
#include <vector>

#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

#include "kdes/core/local_descriptors.h"
#include "kdes/frames/dataset.h"
#include "kdes/io/model_archive.h"
#include "kdes/pipeline/config.h"

namespace kdes::pipeline {

/// \brief Everything LocalExtractor computes for one frame.
struct FrameDescriptors {
  std::map<DescriptorType, LocalDescriptors> local;  ///< pooled types
  Eigen::VectorXf covariance;                        ///< when covariance is chosen
};

/// \brief The chosen descriptors of one frame, before pooling. extract() is const and keeps no
/// state: one object may serve many threads.
class LocalExtractor {
 public:
  /// \throws std::invalid_argument when `types` is empty or the covariance feature codes
  ///         are invalid (an unknown normal method is reported by extract()).
  LocalExtractor(const PipelineConfig& config, const std::vector<DescriptorType>& types);
  ~LocalExtractor();
  LocalExtractor(LocalExtractor&&) noexcept;
  LocalExtractor& operator=(LocalExtractor&&) noexcept;
  const std::vector<DescriptorType>& types() const { return types_; }
  const PipelineConfig& config() const { return config_; }

  /// \brief The local descriptors of every chosen pooled type and, if chosen, the covariance
  /// vector of `frame`.
  /// \throws std::runtime_error naming the frame when a chosen descriptor cannot be
  ///         computed (no colour for an RGB descriptor, covariance with too few points, ...).
  FrameDescriptors extract(const frames::RGBDFrame& frame) const;

 private:
  struct Impl;
  PipelineConfig config_;
  std::vector<DescriptorType> types_;
  std::unique_ptr<Impl> impl_;
};

/// \brief The covariance feature set used for a dataset without colour images (positions, depth
/// derivatives, normals, curvatures: docs/covariance.md).
inline constexpr const char* kDepthOnlyCovarianceFeatures = "PDNKk";

/// \brief The covariance default on depth-only data. When `types` include covariance, the
/// configured feature set is the default one (CovarianceParams().features, which needs
/// colour) and no frame of `dataset` has a colour image, sets config.covariance.features to
/// kDepthOnlyCovarianceFeatures and returns a notice saying so; otherwise changes nothing
/// and returns "". Any other configured set is kept as given (frames it cannot describe
/// are reported as before). The set used is in the configuration every store and model
/// records.
std::string adaptCovarianceToDataset(PipelineConfig& config, const std::vector<DescriptorType>& types,
                                     const frames::Dataset& dataset);

/// \brief The local descriptors of a point-cloud descriptor (size, kpca, spin) of an organised
/// cloud (metres, camera axes, NaN where no reading: geometry::backProject's output) with
/// the parameters of `config` (spin: normals by config.spin.normals), on the dense grid;
/// positions are the package's (reference pixel + 0.5). What LocalExtractor::extract
/// computes for those types. Throws std::invalid_argument for another type.
LocalDescriptors cloudDescriptors(DescriptorType type, const pcl::PointCloud<pcl::PointXYZRGB>::ConstPtr& cloud,
                                  const PipelineConfig& config);

/// \brief One fitted EMK per pooled descriptor type.
using Codebooks = std::map<DescriptorType, pooling::EMK>;

/// \brief How learnCodebooks runs (not what it learns: that is config.codebook).
struct CodebookOptions {
  int threads = 0;  ///< OpenMP threads (0 = all); the codebooks do not depend on it
  std::function<void(const std::string&)> log;  ///< progress and skipped frames (may be empty)
};

/// \brief Learns the codebooks of the pooled types of `extractor` from up to
/// config.codebook.max_frames frames of `dataset`, chosen by a seeded sample
/// (config.codebook.seed); from each, samples_per_frame local descriptors (seeded per
/// frame); k-means with `words` words (fewer when there are fewer samples: the run says
/// so) and EMK's G. Frames that fail to load are skipped (and logged). Deterministic.
/// \throws std::invalid_argument when the dataset has no frames; std::runtime_error when a
///         pooled type has no descriptors in the sampled frames.
Codebooks learnCodebooks(const frames::Dataset& dataset, const LocalExtractor& extractor,
                         const CodebookOptions& options = CodebookOptions());

/// \brief Writes every codebook into the archive group "codebooks/<descriptor>".
void saveCodebooks(io::ModelArchive& archive, const Codebooks& books);
/// \brief Loads the codebooks of `types`; throws io::ModelFileError when one is missing or was
/// made with other EMK parameters than `config`.
Codebooks loadCodebooks(const io::ModelArchive& archive, const std::vector<DescriptorType>& types,
                        const PipelineConfig& config);

/// \brief The descriptors of `types` that need the colour image (<stem>_crop.png) with this
/// configuration: rgb-gradient, rgb-lbp, color, and covariance when its feature set
/// holds C, I or M.
std::vector<DescriptorType> colorDescriptors(const std::vector<DescriptorType>& types, const PipelineConfig& config);
/// \brief Empty when the frames of `dataset` can serve `types`; otherwise why not, when some of
/// the descriptors need colour and no frame of the dataset has a colour image ("the
/// descriptors rgb-gradient need the colour images (<stem>_crop.png); none of the 12
/// frames has one"). Frames with colour missing here and there are left to fail one by one.
std::string missingColorReason(const std::vector<DescriptorType>& types, const PipelineConfig& config,
                               const frames::Dataset& dataset);
/// \brief Whether codebooks learned with `stored` ({"descriptors": "...", "config": {...}}, the
/// `config` entry of kdes_extract's codebooks.h5) serve `types` with `config`: empty if
/// so, else what differs. Compared per descriptor: it must be among the stored ones, and
/// the parameters its codebook depends on must be equal (its own section, "codebook",
/// its "emk" section, and for the point-cloud descriptors "intrinsics" and "seed").
/// So codebooks learned for a superset serve a subset.
std::string codebookMismatch(const nlohmann::json& stored, const std::vector<DescriptorType>& types,
                             const PipelineConfig& config);

/// \brief Frame -> object-level feature vectors by descriptor name (EMK-pooled, or the
/// covariance vector). The power transform is NOT applied here (it belongs to training).
/// operator() is const and keeps no state: one object may serve many threads.
class FeatureExtractor {
 public:
  /// \throws as LocalExtractor, and std::invalid_argument when a pooled type has no codebook.
  FeatureExtractor(const PipelineConfig& config, const std::vector<DescriptorType>& types, Codebooks books);
  /// \brief The features of one frame: descriptorName() -> vector (EMK: featureDim() values).
  /// \throws as LocalExtractor::extract.
  std::map<std::string, Eigen::VectorXf> operator()(const frames::RGBDFrame& frame) const;
  const LocalExtractor& local() const { return local_; }
  const Codebooks& codebooks() const { return books_; }

 private:
  LocalExtractor local_;
  Codebooks books_;
};

}  // namespace kdes::pipeline
