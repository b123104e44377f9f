#include "kdes/pipeline/extractor.h"

#include <omp.h>

#include <pcl/features/normal_3d_omp.h>

#include <algorithm>
#include <filesystem>
#include <stdexcept>

#include "kdes/core/sampling.h"
#include "kdes/features/covariance_descriptor.h"
#include "kdes/features/depth_normals.h"
#include "kdes/features/kpca_shape.h"
#include "kdes/features/size_kdes.h"
#include "kdes/features/spin_kdes.h"
#include "kdes/features/to_local_descriptors.h"
#include "kdes/frames/object_only.h"
#include "kdes/geometry/back_projection.h"
#include "kdes/pooling/kmeans.h"
#include "kdes/pooling/serialization.h"

namespace kdes::pipeline {
namespace {

bool has(const std::vector<DescriptorType>& v, DescriptorType t) { return std::find(v.begin(), v.end(), t) != v.end(); }

template <class Feature>
void setupGrid(Feature& f, int step, int window, std::uint64_t seed) {
  f.setNumberOfThreads(1);  // frames run in parallel; inside a frame, one thread
  f.setGridStep(step);
  f.setWindowSize(window);
  f.setSeed(seed);
}

// A cloud descriptor's keypoints at the package's position: reference pixel + 0.5 (0-based;
// the package stores grid + 19.5 = 1-based reference pixel + 0.5, normalkdes_dense and
// sizekdes_dense), so the EMK pyramid puts each keypoint in the package's cell (emk.h).
template <class Cloud, class Feature>
LocalDescriptors cloudLocalDescriptors(const Cloud& output, const Feature& est, int W, int H) {
  LocalDescriptors d = toLocalDescriptors(output, est.getKeypointSurfaceIndices(), W, H);
  d.positions.array() += 0.5f;
  return d;
}

}  // namespace

LocalDescriptors cloudDescriptors(DescriptorType t, const pcl::PointCloud<pcl::PointXYZRGB>::ConstPtr& cloud,
                                  const PipelineConfig& config_) {
  if (!needsCloud(t)) throw std::invalid_argument("cloudDescriptors: " + descriptorName(t) + " is not a point-cloud descriptor");
  if (!cloud) throw std::invalid_argument("cloudDescriptors: no cloud");
  const int W = static_cast<int>(cloud->width), H = static_cast<int>(cloud->height);
  {
    if (t == DescriptorType::Size) {
      SizeKDES<pcl::PointXYZRGB> est;
      setupGrid(est, config_.size.grid_step, config_.size.window, config_.seed);
      est.setDefinition(config_.size.paper_definition ? SizeDefinition::Paper : SizeDefinition::Package);
      est.setMaxPoints(config_.size.max_points);
      est.setGamma(config_.size.gamma);
      est.setBasis(0.0, config_.size.basis_max, config_.size.basis_size);
      est.setDimension(config_.size.dim);
      est.setInputCloud(cloud);
      pcl::PointCloud<SizeKDESSignature50> o;
      est.compute(o);
      return cloudLocalDescriptors(o, est, W, H);
    }
    if (t == DescriptorType::KPCA) {
      KPCAShape<pcl::PointXYZRGB> est;
      setupGrid(est, config_.kpca.grid_step, config_.kpca.window, config_.seed);
      est.setRadiusSearch(config_.kpca.radius);
      est.setMaxPoints(config_.kpca.max_points);
      est.setGamma(config_.kpca.gamma);
      est.setDimension(config_.kpca.dim);
      est.setInputCloud(cloud);
      pcl::PointCloud<KPCAShapeSignature50> o;
      est.compute(o);
      return cloudLocalDescriptors(o, est, W, H);
    }
    if (t == DescriptorType::Spin) {
      auto normals = std::make_shared<pcl::PointCloud<pcl::Normal>>();
      const NormalParams& np = config_.spin.normals;
      if (np.method == "depth") {
        DepthNormalEstimation<pcl::PointXYZRGB, pcl::Normal> ne;
        ne.setNumberOfThreads(1);
        ne.setHalfWindow(np.half_window);
        ne.setDepthBand(np.depth_band);
        ne.setDepthQuantum(np.depth_quantum);
        ne.setInputCloud(cloud);
        ne.compute(*normals);
      } else if (np.method == "pcl") {
        pcl::NormalEstimationOMP<pcl::PointXYZRGB, pcl::Normal> ne(1);
        ne.setRadiusSearch(np.pcl_radius);
        ne.setViewPoint(0, 0, 0);
        ne.setInputCloud(cloud);
        ne.compute(*normals);
        // The package's convention (n . p >= 0), so spin attributes match either way.
        for (std::size_t i = 0; i < normals->size(); ++i) {
          auto& n = (*normals)[i];
          const auto& p = (*cloud)[i];
          if (n.normal_x * p.x + n.normal_y * p.y + n.normal_z * p.z < 0) {
            n.normal_x = -n.normal_x;
            n.normal_y = -n.normal_y;
            n.normal_z = -n.normal_z;
          }
        }
      } else {
        throw std::invalid_argument("spin.normals.method must be \"depth\" or \"pcl\", got \"" + np.method + "\"");
      }
      SpinKDES<pcl::PointXYZRGB, pcl::Normal> est;
      setupGrid(est, config_.spin.grid_step, config_.spin.window, config_.seed);
      est.setRadiusSearch(config_.spin.radius);
      est.setMinPoints(config_.spin.min_points);
      est.setMaxPoints(config_.spin.max_points);
      est.setDimension(config_.spin.dim);
      est.setInputCloud(cloud);
      est.setInputNormals(normals);
      pcl::PointCloud<SpinKDESSignature200> o;
      est.compute(o);
      return cloudLocalDescriptors(o, est, W, H);
    }
  }
  return {};
}

struct LocalExtractor::Impl {
  image::GradientKDES depth_gradient, rgb_gradient;
  image::LBPKDES depth_lbp, rgb_lbp;
  image::ColorKDES color;
  explicit Impl(const PipelineConfig& c)
      : depth_gradient(c.depth_gradient), rgb_gradient(c.rgb_gradient), depth_lbp(c.depth_lbp), rgb_lbp(c.rgb_lbp),
        color(c.color) {}
};

LocalExtractor::LocalExtractor(const PipelineConfig& config, const std::vector<DescriptorType>& types)
    : config_(config), types_(types), impl_(std::make_unique<Impl>(config)) {
  if (types_.empty()) throw std::invalid_argument("LocalExtractor: no descriptors chosen");
  if (has(types_, DescriptorType::Covariance)) CovarianceFeatureSet::parse(config_.covariance.features);  // fail early on bad codes
}

LocalExtractor::~LocalExtractor() = default;
LocalExtractor::LocalExtractor(LocalExtractor&&) noexcept = default;
LocalExtractor& LocalExtractor::operator=(LocalExtractor&&) noexcept = default;

FrameDescriptors LocalExtractor::extract(const frames::RGBDFrame& input) const {
  // Object only: every descriptor sees the object's pixels in a crop of its box (a frame
  // and a segmented cloud of the same view then give the same descriptors).
  const frames::RGBDFrame object =
      config_.object_only.enabled ? frames::objectOnlyFrame(input, config_.object_only.margin, config_.object_only.erosion) : frames::RGBDFrame();
  const frames::RGBDFrame& frame = config_.object_only.enabled ? object : input;
  FrameDescriptors out;
  const std::string who = frame.id.name();
  auto needColor = [&](DescriptorType t) {
    if (frame.color.empty())
      throw std::runtime_error(who + ": " + descriptorName(t) + " needs the colour image, which this frame lacks");
  };
  for (DescriptorType t : {DescriptorType::DepthGradient, DescriptorType::DepthLBP, DescriptorType::RGBGradient,
                           DescriptorType::RGBLBP, DescriptorType::Color}) {
    if (!has(types_, t)) continue;
    LocalDescriptors d;
    switch (t) {
      case DescriptorType::DepthGradient: impl_->depth_gradient.compute(frame.depth, cv::Mat(), d); break;
      case DescriptorType::DepthLBP: impl_->depth_lbp.compute(frame.depth, cv::Mat(), d); break;
      case DescriptorType::RGBGradient: needColor(t); impl_->rgb_gradient.compute(frame.color, cv::Mat(), d); break;
      case DescriptorType::RGBLBP: needColor(t); impl_->rgb_lbp.compute(frame.color, cv::Mat(), d); break;
      case DescriptorType::Color: needColor(t); impl_->color.compute(frame.color, cv::Mat(), d); break;
      default: break;
    }
    out.local[t] = std::move(d);
  }

  const bool cloud_needed = has(types_, DescriptorType::Size) || has(types_, DescriptorType::KPCA) ||
                            has(types_, DescriptorType::Spin);
  if (cloud_needed) {
    auto cloud = std::make_shared<pcl::PointCloud<pcl::PointXYZRGB>>();
    geometry::backProject(frame, config_.intrinsics, *cloud);
    for (DescriptorType t : {DescriptorType::Size, DescriptorType::KPCA, DescriptorType::Spin})
      if (has(types_, t)) out.local[t] = cloudDescriptors(t, cloud, config_);
  }

  if (has(types_, DescriptorType::Covariance)) {
    std::string reason;
    out.covariance = computeCovarianceDescriptor(frame, config_.covariance.features, config_.covariance.options, &reason);
    if (!reason.empty() || out.covariance.size() == 0 || !out.covariance.allFinite())
      throw std::runtime_error(who + ": covariance descriptor: " + (reason.empty() ? "non-finite values" : reason));
  }
  return out;
}

std::string adaptCovarianceToDataset(PipelineConfig& config, const std::vector<DescriptorType>& types,
                                     const frames::Dataset& dataset) {
  if (!has(types, DescriptorType::Covariance) || dataset.empty()) return "";
  if (config.covariance.features != CovarianceParams().features) return "";
  for (const auto& e : dataset.entries()) {
    std::error_code ec;
    if (!e.paths.color.empty() && std::filesystem::exists(e.paths.color, ec)) return "";
  }
  const std::string from = config.covariance.features;
  config.covariance.features = kDepthOnlyCovarianceFeatures;
  return "covariance: no frame has a colour image, so the depth-only feature set " +
         config.covariance.features + " is used instead of the default " + from +
         " (set covariance.features in --config to choose another)";
}

Codebooks learnCodebooks(const frames::Dataset& dataset, const LocalExtractor& extractor, const CodebookOptions& opt) {
  const PipelineConfig& cfg = extractor.config();
  auto log = opt.log ? opt.log : [](const std::string&) {};
  std::vector<DescriptorType> pooled;
  for (DescriptorType t : extractor.types())
    if (isPooled(t)) pooled.push_back(t);
  Codebooks books;
  if (pooled.empty()) return books;
  const int n = static_cast<int>(dataset.size());
  if (n == 0) throw std::invalid_argument("codebooks: the dataset has no frames");
  const int k = cfg.codebook.max_frames > 0 ? std::min(n, cfg.codebook.max_frames) : n;
  const std::vector<int> chosen = core::sampleWithoutReplacement(n, k, cfg.codebook.seed);
  log("codebooks: sampling " + std::to_string(cfg.codebook.samples_per_frame) + " descriptors from each of " +
      std::to_string(k) + " frames");

  // samples[type][j]: descriptors sampled from chosen frame j (seeded by its position j).
  std::map<DescriptorType, std::vector<Eigen::MatrixXf>> samples;
  for (DescriptorType t : pooled) samples[t].resize(chosen.size());
  const int threads = opt.threads > 0 ? opt.threads : omp_get_max_threads();
  std::vector<std::string> errors(chosen.size());
#pragma omp parallel for schedule(dynamic, 1) num_threads(threads)
  for (long j = 0; j < static_cast<long>(chosen.size()); ++j) {
    try {
      const frames::RGBDFrame frame = dataset.load(static_cast<std::size_t>(chosen[j]));
      const FrameDescriptors d = extractor.extract(frame);
      for (DescriptorType t : pooled)
        samples[t][j] = pooling::sampleFrameDescriptors(d.local.at(t), cfg.codebook.samples_per_frame,
                                                        cfg.codebook.seed + static_cast<std::uint64_t>(t) + 1,
                                                        static_cast<std::uint64_t>(j));
    } catch (const std::exception& e) {
      errors[j] = e.what();
    }
  }
  for (std::size_t j = 0; j < errors.size(); ++j)
    if (!errors[j].empty()) log("codebooks: skipped frame " + dataset.entries()[chosen[j]].id.name() + ": " + errors[j]);

  for (DescriptorType t : pooled) {
    long total = 0;
    int dim = 0;
    for (const auto& m : samples[t]) {
      total += m.cols();
      if (m.cols() > 0) dim = static_cast<int>(m.rows());
    }
    if (total == 0)
      throw std::runtime_error("codebooks: no " + descriptorName(t) + " descriptors in the sampled frames");
    Eigen::MatrixXf all(dim, total);
    long c = 0;
    for (const auto& m : samples[t])
      if (m.cols() > 0) {
        all.middleCols(c, m.cols()) = m;
        c += m.cols();
      }
    pooling::KMeansParams kp;
    kp.num_words = cfg.codebook.words;
    if (total < kp.num_words) {
      log("codebooks: " + descriptorName(t) + ": only " + std::to_string(total) + " samples for " +
          std::to_string(kp.num_words) + " words; using " + std::to_string(total) + " words");
      kp.num_words = static_cast<int>(total);
    }
    kp.max_iterations = cfg.codebook.iterations;
    kp.init = cfg.codebook.kmeans_plus_plus ? pooling::KMeansInit::KMeansPlusPlus : pooling::KMeansInit::RandomSamples;
    kp.empty_words = cfg.codebook.empty_words;
    kp.seed = cfg.codebook.seed * 1000003ULL + static_cast<std::uint64_t>(t);
    kp.num_threads = threads;
    const pooling::KMeansResult km = pooling::KMeans(kp).fit(all);
    pooling::EMK emk(cfg.emk.at(t));
    emk.fit(km.centers);
    log("codebooks: " + descriptorName(t) + ": " + std::to_string(km.centers.cols()) + " words from " +
        std::to_string(total) + " samples (" + std::to_string(km.iterations) + " k-means iterations, " +
        std::to_string(km.empty_cluster_moves) + " empty words met)");
    books.emplace(t, std::move(emk));
  }
  return books;
}

void saveCodebooks(io::ModelArchive& archive, const Codebooks& books) {
  for (const auto& [t, emk] : books) pooling::saveEMK(archive, "codebooks/" + descriptorName(t), emk);
}

Codebooks loadCodebooks(const io::ModelArchive& archive, const std::vector<DescriptorType>& types,
                        const PipelineConfig& config) {
  Codebooks books;
  for (DescriptorType t : types) {
    if (!isPooled(t)) continue;
    const std::string group = "codebooks/" + descriptorName(t);
    if (!archive.containsGroup(group))
      throw io::ModelFileError(io::ModelFileError::Kind::MissingEntry, archive.source(),
                               "no codebook for descriptor " + descriptorName(t));
    books.emplace(t, pooling::loadEMK(archive, group, config.emk.at(t)));
  }
  return books;
}

std::vector<DescriptorType> colorDescriptors(const std::vector<DescriptorType>& types, const PipelineConfig& config) {
  std::vector<DescriptorType> out;
  for (DescriptorType t : types) {
    bool color = needsColor(t);
    if (t == DescriptorType::Covariance) {
      try {
        color = CovarianceFeatureSet::parse(config.covariance.features).needsColor();
      } catch (const std::invalid_argument&) {
        color = false;  // a bad feature string is reported where the descriptor is built
      }
    }
    if (color) out.push_back(t);
  }
  return out;
}

std::string missingColorReason(const std::vector<DescriptorType>& types, const PipelineConfig& config,
                               const frames::Dataset& dataset) {
  const std::vector<DescriptorType> need = colorDescriptors(types, config);
  if (need.empty() || dataset.empty()) return {};
  for (const auto& e : dataset.entries()) {
    std::error_code ec;
    if (!e.paths.color.empty() && std::filesystem::exists(e.paths.color, ec)) return {};
  }
  std::string why = "the descriptor" + std::string(need.size() > 1 ? "s " : " ") + joinDescriptorNames(need) +
                    (need.size() > 1 ? " need" : " needs") +
                    " the colour images (<stem>_crop.png), and none of the " + std::to_string(dataset.size()) +
                    " frames has one (depth-only data: use depth descriptors";
  if (std::find(need.begin(), need.end(), DescriptorType::Covariance) != need.end())
    why += ", or a covariance feature set without C, I, M such as \"PDNKk\"";
  return why + ")";
}

std::string codebookMismatch(const nlohmann::json& stored, const std::vector<DescriptorType>& types,
                             const PipelineConfig& config) {
  if (!stored.is_object() || !stored.contains("descriptors") || !stored["descriptors"].is_string() ||
      !stored.contains("config") || !stored["config"].is_object())
    return "the codebook file's config entry is not {\"descriptors\": ..., \"config\": {...}}";
  std::vector<DescriptorType> have;
  try {
    have = parseDescriptorList(stored["descriptors"].get<std::string>());
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  const nlohmann::json& old_cfg = stored["config"];
  const nlohmann::json new_cfg = toJson(config);
  std::vector<std::string> diffs;
  auto compare = [&](const std::string& what, const nlohmann::json::json_pointer& ptr) {
    const nlohmann::json a = old_cfg.contains(ptr) ? old_cfg.at(ptr) : nlohmann::json();
    const nlohmann::json b = new_cfg.contains(ptr) ? new_cfg.at(ptr) : nlohmann::json();
    if (a == b) return;
    if (!a.is_object() || !b.is_object()) {
      diffs.push_back(what + ": " + ptr.to_string() + " is " + a.dump() + " in the codebooks, " + b.dump() + " here");
      return;
    }
    const nlohmann::json fa = a.flatten(), fb = b.flatten();
    for (const auto& [k, v] : fb.items())
      if (!fa.contains(k) || fa.at(k) != v)
        diffs.push_back(what + ": " + ptr.to_string() + k + " is " + (fa.contains(k) ? fa.at(k).dump() : "absent") +
                        " in the codebooks, " + v.dump() + " here");
    for (const auto& [k, v] : fa.items())
      if (!fb.contains(k)) diffs.push_back(what + ": " + ptr.to_string() + k + " is " + v.dump() + " in the codebooks, absent here");
  };
  for (DescriptorType t : types) {
    if (!isPooled(t)) continue;  // covariance has no codebook
    const std::string name = descriptorName(t);
    if (std::find(have.begin(), have.end(), t) == have.end()) {
      diffs.push_back(name + ": the codebooks were learned for " + joinDescriptorNames(have) + " only");
      continue;
    }
    compare(name, nlohmann::json::json_pointer("/" + name));
    compare(name, nlohmann::json::json_pointer("/codebook"));
    compare(name, nlohmann::json::json_pointer("/emk/" + name));
    compare(name, nlohmann::json::json_pointer("/object_only"));
    if (needsCloud(t)) {
      compare(name, nlohmann::json::json_pointer("/intrinsics"));
      compare(name, nlohmann::json::json_pointer("/seed"));
    }
  }
  std::string out;
  for (const auto& d : diffs) out += (out.empty() ? "" : "; ") + d;
  return out;
}

FeatureExtractor::FeatureExtractor(const PipelineConfig& config, const std::vector<DescriptorType>& types,
                                   Codebooks books)
    : local_(config, types), books_(std::move(books)) {
  for (DescriptorType t : types)
    if (isPooled(t) && !books_.count(t))
      throw std::invalid_argument("FeatureExtractor: no codebook for " + descriptorName(t));
}

std::map<std::string, Eigen::VectorXf> FeatureExtractor::operator()(const frames::RGBDFrame& frame) const {
  const FrameDescriptors d = local_.extract(frame);
  std::map<std::string, Eigen::VectorXf> out;
  for (const auto& [t, local] : d.local) out[descriptorName(t)] = books_.at(t).pool(local);
  if (d.covariance.size() > 0) out[descriptorName(DescriptorType::Covariance)] = d.covariance;
  return out;
}

}  // namespace kdes::pipeline
