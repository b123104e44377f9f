#include "kdes/pipeline/config.h"

#include <cctype>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>
#include <set>
#include <stdexcept>
#include <type_traits>
#include <utility>
#include <vector>

#include "kdes/io/json_fields.h"
#include "kdes/io/yaml_json.h"
#include "kdes/pooling/emk_defaults.h"

// Enum names in config files.
namespace kdes::image {
NLOHMANN_JSON_SERIALIZE_ENUM(WeightNormalization, {{WeightNormalization::Package, "package"},
                                                   {WeightNormalization::Paper, "paper"}})
NLOHMANN_JSON_SERIALIZE_ENUM(OrientationBasis, {{OrientationBasis::Grid, "grid"}, {OrientationBasis::Circle, "circle"}})
NLOHMANN_JSON_SERIALIZE_ENUM(ColorVariant, {{ColorVariant::RGB, "rgb"}, {ColorVariant::NormalizedRGB, "normalized-rgb"}})
}  // namespace kdes::image
namespace kdes::core {
NLOHMANN_JSON_SERIALIZE_ENUM(KpcaNormalization, {{KpcaNormalization::Package, "package"},
                                                 {KpcaNormalization::Paper, "paper"}})
}  // namespace kdes::core

namespace kdes::pooling {
NLOHMANN_JSON_SERIALIZE_ENUM(EmptyWordRule, {{EmptyWordRule::KeepCentre, "keep"},
                                             {EmptyWordRule::MoveToFarthest, "farthest"}})
}  // namespace kdes::pooling

namespace kdes::pipeline {
namespace {

using nlohmann::json;

// One visitor walks every field for both directions, so reading and writing cannot drift.
struct Writer {
  json& j;
  template <class T>
  void operator()(const char* key, const T& v) {
    j[key] = v;
  }
  template <class F>
  void group(const char* key, F&& f) {
    json sub = json::object();
    Writer w{sub};
    f(w);
    j[key] = sub;
  }
  // A group written only when `present` (a setting whose default is absent from the JSON).
  template <class F>
  void optionalGroup(const char* key, bool present, F&& f) {
    if (present) group(key, std::forward<F>(f));
  }
};

// Numbers are checked before conversion: nlohmann's get<int>() of 1e99 (or of 2^40) is a
// float-to-int overflow, undefined behaviour (found by test/fuzz/fuzz_config). Integer
// fields take JSON integers in the type's range, floating fields finite numbers in range,
// booleans only true/false (io::jsonFits, shared with the model-file readers); the same
// for every element of a list field (`pyramid_levels: [1e99]`, or `[.nan]` from YAML, found
// by test/fuzz/fuzz_yaml_config).
template <class T>
struct IsVector : std::false_type {};
template <class E, class A>
struct IsVector<std::vector<E, A>> : std::true_type {};

struct Reader {
  const json& j;
  std::string path;
  std::set<std::string> seen;
  template <class T>
  void operator()(const char* key, T& v) {
    seen.insert(key);
    if (!j.contains(key)) return;
    const json& x = j.at(key);
    T parsed = v;
    if constexpr (std::is_arithmetic_v<T>) {
      if (!io::jsonFits<T>(x))
        throw std::invalid_argument("config: " + path + key + ": value " + x.dump() + " is not " + io::jsonKindName<T>());
    } else if constexpr (IsVector<T>::value) {
      using E = typename T::value_type;
      if constexpr (std::is_arithmetic_v<E>) {
        if (!x.is_array())
          throw std::invalid_argument("config: " + path + key + ": value " + x.dump() + " is not a list");
        for (const json& e : x)
          if (!io::jsonFits<E>(e))
            throw std::invalid_argument("config: " + path + key + ": element " + e.dump() + " is not " +
                                        io::jsonKindName<E>());
      }
    }
    try {
      parsed = x.get<T>();
    } catch (const std::exception&) {
      throw std::invalid_argument("config: " + path + key + ": value " + x.dump() + " has the wrong type or is unknown");
    }
    if constexpr (!std::is_enum_v<T>) {
      // nlohmann maps unknown enum strings to the first value; check by round trip.
    } else if (json(parsed) != x) {
      throw std::invalid_argument("config: " + path + key + ": unknown value " + x.dump());
    }
    v = parsed;
  }
  template <class F>
  void group(const char* key, F&& f) {
    seen.insert(key);
    if (!j.contains(key)) return;
    if (!j.at(key).is_object()) throw std::invalid_argument("config: " + path + key + " must be an object");
    Reader r{j.at(key), path + key + ".", {}};
    f(r);
    r.finish();
  }
  template <class F>
  void optionalGroup(const char* key, bool, F&& f) {
    group(key, std::forward<F>(f));
  }
  void finish() const {
    for (auto it = j.begin(); it != j.end(); ++it)
      if (!seen.count(it.key())) throw std::invalid_argument("config: unknown key " + path + it.key());
  }
};

template <class V>
void visitGrid(V& v, image::GridParams& g) {
  v("patch_size", g.patch_size);
  v("step", g.step);
}
template <class V>
void visitResize(V& v, image::ResizeRule& r) {
  v("enabled", r.enabled);
  v("max_side", r.max_side);
  v("min_side", r.min_side);
}
template <class V>
void visit(V& v, image::GradientKDESParams& p) {
  v.group("grid", [&](auto& s) { visitGrid(s, p.grid); });
  v("sigma_edge", p.sigma_edge);
  v("magnitude_floor", p.magnitude_floor);
  v("weights", p.weights);
  v("contrast", p.contrast);
  v("paper_epsilon", p.paper_epsilon);
  v("orientation_basis", p.orientation_basis);
  v("orientation_grid", p.orientation_grid);
  v("circle_points", p.circle_points);
  v("gamma_o", p.gamma_o);
  v("spatial_grid", p.spatial_grid);
  v("gamma_s", p.gamma_s);
  v("dim", p.dim);
  v("normalization", p.normalization);
  v.group("resize", [&](auto& s) { visitResize(s, p.resize); });
}
template <class V>
void visit(V& v, image::LBPKDESParams& p) {
  v.group("grid", [&](auto& s) { visitGrid(s, p.grid); });
  v("weights", p.weights);
  v("contrast", p.contrast);
  v("paper_epsilon", p.paper_epsilon);
  v("gamma_b", p.gamma_b);
  v("spatial_grid", p.spatial_grid);
  v("gamma_s", p.gamma_s);
  v("dim", p.dim);
  v("normalization", p.normalization);
  v.group("resize", [&](auto& s) { visitResize(s, p.resize); });
}
template <class V>
void visit(V& v, image::ColorKDESParams& p) {
  v.group("grid", [&](auto& s) { visitGrid(s, p.grid); });
  v("variant", p.variant);
  v("color_grid", p.color_grid);
  v("gamma_c", p.gamma_c);
  v("spatial_grid", p.spatial_grid);
  v("gamma_s", p.gamma_s);
  v("dim", p.dim);
  v("nrgb_window", p.nrgb_window);
  v("nrgb_epsilon", p.nrgb_epsilon);
  v("nrgb_divisor", p.nrgb_divisor);
  v("weights", p.weights);
  v("contrast", p.contrast);
  v("paper_epsilon", p.paper_epsilon);
  v("normalization", p.normalization);
  v.group("resize", [&](auto& s) { visitResize(s, p.resize); });
}
template <class V>
void visit(V& v, SizeParams& p) {
  v("paper_definition", p.paper_definition);
  v("max_points", p.max_points);
  v("gamma", p.gamma);
  v("basis_size", p.basis_size);
  v("basis_max", p.basis_max);
  v("dim", p.dim);
  v("grid_step", p.grid_step);
  v("window", p.window);
}
template <class V>
void visit(V& v, KPCAParams& p) {
  v("radius", p.radius);
  v("max_points", p.max_points);
  v("gamma", p.gamma);
  v("dim", p.dim);
  v("grid_step", p.grid_step);
  v("window", p.window);
}
template <class V>
void visit(V& v, SpinParams& p) {
  v("radius", p.radius);
  v("min_points", p.min_points);
  v("max_points", p.max_points);
  v("dim", p.dim);
  v("grid_step", p.grid_step);
  v("window", p.window);
  v.group("normals", [&](auto& s) {
    s("method", p.normals.method);
    s("half_window", p.normals.half_window);
    s("depth_band", p.normals.depth_band);
    s("pcl_radius", p.normals.pcl_radius);
    s("depth_quantum", p.normals.depth_quantum);
  });
}
template <class V>
void visit(V& v, CovarianceParams& p) {
  v("features", p.features);
  v("radius", p.options.features.radius_m);
  v("max_points", p.options.features.max_points);
  v("use_mask", p.options.features.use_mask);
  v("relative_eps", p.options.matrix.relative_eps);
  v("min_points", p.options.matrix.min_points);
}
template <class V>
void visit(V& v, CodebookParams& p) {
  v("words", p.words);
  v("iterations", p.iterations);
  v("samples_per_frame", p.samples_per_frame);
  v("max_frames", p.max_frames);
  v("kmeans_plus_plus", p.kmeans_plus_plus);
  v("empty_words", p.empty_words);
  v("seed", p.seed);
}
template <class V>
void visit(V& v, pooling::EMKParams& p) {
  v("gamma", p.gamma);
  v("pyramid_levels", p.pyramid_levels);
  v("strongest_per_word", p.strongest_per_word);
  v("ridge", p.ridge);
}

template <class V>
void visitAll(V& v, PipelineConfig& c) {
  v.group("depth-gradient", [&](auto& s) { visit(s, c.depth_gradient); });
  v.group("rgb-gradient", [&](auto& s) { visit(s, c.rgb_gradient); });
  v.group("depth-lbp", [&](auto& s) { visit(s, c.depth_lbp); });
  v.group("rgb-lbp", [&](auto& s) { visit(s, c.rgb_lbp); });
  v.group("color", [&](auto& s) { visit(s, c.color); });
  v.group("size", [&](auto& s) { visit(s, c.size); });
  v.group("kpca", [&](auto& s) { visit(s, c.kpca); });
  v.group("spin", [&](auto& s) { visit(s, c.spin); });
  v.group("covariance", [&](auto& s) { visit(s, c.covariance); });
  v.group("codebook", [&](auto& s) { visit(s, c.codebook); });
  // Written only when enabled: the default configuration's JSON (and so every default
  // store and model file) is what it was before the option existed.
  v.optionalGroup("object_only", c.object_only.enabled, [&](auto& s) {
    s("enabled", c.object_only.enabled);
    s("margin", c.object_only.margin);
    s("erosion", c.object_only.erosion);
  });
  v.group("emk", [&](auto& s) {
    for (auto& entry : c.emk) {  // not a structured binding: C++17 lambdas cannot capture one (clang)
      auto& params = entry.second;
      const std::string name = descriptorName(entry.first);
      s.group(name.c_str(), [&](auto& e) { visit(e, params); });
    }
  });
  v("power", c.power);
  v.group("intrinsics", [&](auto& s) {
    s("fx", c.intrinsics.fx);
    s("fy", c.intrinsics.fy);
    s("cx", c.intrinsics.cx);
    s("cy", c.intrinsics.cy);
    s("width", c.intrinsics.width);
    s("height", c.intrinsics.height);
  });
  v("seed", c.seed);
}

double packageGamma(DescriptorType t) {
  switch (t) {
    case DescriptorType::DepthGradient: return pooling::packageEmkGamma("depth_gradient");
    case DescriptorType::RGBGradient: return pooling::packageEmkGamma("rgb_gradient");
    case DescriptorType::DepthLBP: return pooling::packageEmkGamma("depth_lbp");
    case DescriptorType::RGBLBP: return pooling::packageEmkGamma("rgb_lbp");
    case DescriptorType::Size: return pooling::packageEmkGamma("size");
    case DescriptorType::Spin: return pooling::packageEmkGamma("spin");
    case DescriptorType::Color: return pooling::packageEmkGamma("color");
    // Not in the package: KPCA eigenvalues (of K / n) lie in [0, 1] like spin features;
    // the spin gamma is the starting point (docs/pipeline.md).
    case DescriptorType::KPCA: return pooling::packageEmkGamma("spin");
    case DescriptorType::Covariance: return 0.0;
  }
  return 0.0;
}

}  // namespace

PipelineConfig::PipelineConfig() {
  for (DescriptorType t : allDescriptorTypes()) {
    if (!isPooled(t)) continue;
    pooling::EMKParams p;
    p.gamma = packageGamma(t);
    emk[t] = p;
  }
}

nlohmann::json toJson(const PipelineConfig& c) {
  json j = json::object();
  Writer w{j};
  visitAll(w, const_cast<PipelineConfig&>(c));
  return j;
}

PipelineConfig configFromJson(const nlohmann::json& j) {
  if (!j.is_object()) throw std::invalid_argument("config: the top level must be a JSON object");
  PipelineConfig c;
  Reader r{j, "", {}};
  visitAll(r, c);
  r.finish();
  if (c.object_only.margin < 0 || c.object_only.margin > 256)
    throw std::invalid_argument("config: object_only.margin: value " + std::to_string(c.object_only.margin) +
                                " is not in 0..256 (pixels)");
  if (c.object_only.erosion < 0 || c.object_only.erosion > 16)
    throw std::invalid_argument("config: object_only.erosion: value " + std::to_string(c.object_only.erosion) +
                                " is not in 0..16 (pixels)");
  return c;
}

bool isYamlPath(const std::string& path) {
  const std::string ext = std::filesystem::path(path).extension().string();
  std::string lower;
  for (char ch : ext) lower += static_cast<char>(std::tolower(static_cast<unsigned char>(ch)));
  return lower == ".yaml" || lower == ".yml";
}

PipelineConfig loadConfigFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error(path + ": cannot open config file");
  json j;
  if (isYamlPath(path)) {
    const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    if (in.bad()) throw std::runtime_error(path + ": read error");
    j = io::parseYaml(text, path);  // throws "<path>: not valid YAML: ..."
    if (j.is_null()) j = json::object();  // an empty YAML file: the defaults
  } else {
    try {
      j = json::parse(in);
    } catch (const std::exception& e) {
      throw std::runtime_error(path + ": not valid JSON: " + e.what());
    }
  }
  try {
    return configFromJson(j);
  } catch (const std::exception& e) {
    throw std::runtime_error(path + ": " + e.what());
  }
}

}  // namespace kdes::pipeline
