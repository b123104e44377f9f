// Synthetic dataset writer (see kdes/synth/generator.h).
#include "kdes/synth/generator.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <stdexcept>
#include <system_error>

#include "kdes/core/sampling.h"

namespace fs = std::filesystem;

namespace kdes::synth {
namespace {

struct Design {
  Shape shape;
  double radius, height, width, depth, minor, head_ratio;
  double colour[3], secondary[3];
  Texture texture;
  double period;
};

// Hand-made instances: within a category they differ in size, proportions, colour and
// texture; across categories the shapes differ (so depth alone separates categories).
// Fields: shape, radius, height, width, depth, minor radius, head ratio, colour,
// secondary colour, texture, texture period (all lengths in metres).
const std::vector<std::pair<std::string, std::vector<Design>>>& designs() {
  static const std::vector<std::pair<std::string, std::vector<Design>>> d = {
      {"sphere",
       {{Shape::Sphere, 0.035, 0, 0, 0, 0, 0, {0.85, 0.15, 0.12}, {1, 1, 1}, Texture::Plain, 0.02},
        {Shape::Sphere, 0.050, 0, 0, 0, 0, 0, {0.20, 0.65, 0.25}, {0.95, 0.95, 0.85}, Texture::Stripes, 0.018},
        {Shape::Sphere, 0.060, 0, 0, 0, 0, 0, {0.15, 0.30, 0.80}, {0.90, 0.80, 0.20}, Texture::Noise, 0.03},
        {Shape::Sphere, 0.045, 0, 0, 0, 0, 0, {0.90, 0.80, 0.15}, {0.10, 0.10, 0.10}, Texture::Checker, 0.02}}},
      {"box",
       {{Shape::Box, 0, 0.13, 0.09, 0.06, 0, 0, {0.90, 0.50, 0.10}, {0.95, 0.95, 0.90}, Texture::Checker, 0.025},
        {Shape::Box, 0, 0.07, 0.07, 0.07, 0, 0, {0.10, 0.60, 0.60}, {1, 1, 1}, Texture::Plain, 0.02},
        {Shape::Box, 0, 0.08, 0.14, 0.05, 0, 0, {0.55, 0.25, 0.65}, {0.95, 0.85, 0.30}, Texture::Stripes, 0.02},
        {Shape::Box, 0, 0.05, 0.12, 0.10, 0, 0, {0.70, 0.10, 0.20}, {0.20, 0.20, 0.70}, Texture::Noise, 0.03}}},
      {"cylinder",
       {{Shape::Cylinder, 0.033, 0.12, 0, 0, 0, 0, {0.80, 0.10, 0.10}, {0.85, 0.85, 0.85}, Texture::Stripes, 0.02},
        {Shape::Cylinder, 0.050, 0.08, 0, 0, 0, 0, {0.95, 0.85, 0.20}, {1, 1, 1}, Texture::Plain, 0.02},
        {Shape::Cylinder, 0.032, 0.17, 0, 0, 0, 0, {0.20, 0.55, 0.20}, {0.60, 0.40, 0.20}, Texture::Noise, 0.03},
        {Shape::Cylinder, 0.045, 0.15, 0, 0, 0, 0, {0.20, 0.20, 0.25}, {0.90, 0.90, 0.95}, Texture::Checker, 0.025}}},
      {"cone",
       {{Shape::Cone, 0.050, 0.12, 0, 0, 0, 0, {0.95, 0.45, 0.05}, {0.95, 0.95, 0.95}, Texture::Stripes, 0.025},
        {Shape::Cone, 0.038, 0.17, 0, 0, 0, 0, {0.15, 0.35, 0.85}, {1, 1, 1}, Texture::Plain, 0.02},
        {Shape::Cone, 0.070, 0.09, 0, 0, 0, 0, {0.55, 0.35, 0.20}, {0.85, 0.75, 0.55}, Texture::Noise, 0.025},
        {Shape::Cone, 0.055, 0.14, 0, 0, 0, 0, {0.85, 0.20, 0.60}, {0.20, 0.20, 0.20}, Texture::Checker, 0.025}}},
      {"torus",
       {{Shape::Torus, 0.060, 0, 0, 0, 0.016, 0, {0.90, 0.55, 0.65}, {1, 1, 1}, Texture::Plain, 0.02},
        {Shape::Torus, 0.070, 0, 0, 0, 0.021, 0, {0.60, 0.40, 0.20}, {0.35, 0.20, 0.10}, Texture::Noise, 0.02},
        {Shape::Torus, 0.048, 0, 0, 0, 0.011, 0, {0.70, 0.70, 0.75}, {0.20, 0.45, 0.85}, Texture::Checker, 0.015},
        {Shape::Torus, 0.062, 0, 0, 0, 0.013, 0, {0.20, 0.70, 0.40}, {0.95, 0.95, 0.30}, Texture::Stripes, 0.008}}},
      {"mug",
       {{Shape::Mug, 0.040, 0.100, 0, 0, 0.005, 0, {0.95, 0.95, 0.92}, {0.80, 0.10, 0.10}, Texture::Stripes, 0.02},
        {Shape::Mug, 0.034, 0.120, 0, 0, 0.006, 0, {0.15, 0.25, 0.70}, {1, 1, 1}, Texture::Plain, 0.02},
        {Shape::Mug, 0.050, 0.085, 0, 0, 0.007, 0, {0.25, 0.60, 0.30}, {0.95, 0.90, 0.70}, Texture::Checker, 0.02},
        {Shape::Mug, 0.045, 0.110, 0, 0, 0.006, 0, {0.60, 0.30, 0.15}, {0.90, 0.75, 0.50}, Texture::Noise, 0.025}}},
      {"snowman",
       {{Shape::Snowman, 0.040, 0, 0, 0, 0, 0.65, {0.95, 0.95, 0.95}, {1, 1, 1}, Texture::Plain, 0.02},
        {Shape::Snowman, 0.050, 0, 0, 0, 0, 0.55, {0.60, 0.80, 0.95}, {0.95, 0.95, 1.0}, Texture::Noise, 0.025},
        {Shape::Snowman, 0.030, 0, 0, 0, 0, 0.85, {0.90, 0.80, 0.60}, {0.60, 0.30, 0.20}, Texture::Stripes, 0.015},
        {Shape::Snowman, 0.045, 0, 0, 0, 0, 0.70, {0.85, 0.30, 0.30}, {0.95, 0.95, 0.95}, Texture::Checker, 0.02}}},
  };
  return d;
}

void writeAtomically(const fs::path& path, const std::vector<unsigned char>& bytes) {
  const fs::path tmp = path.string() + ".tmp";
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out) throw std::runtime_error(tmp.string() + ": cannot open for writing");
    out.write(reinterpret_cast<const char*>(bytes.data()), static_cast<std::streamsize>(bytes.size()));
    out.close();
    if (!out) throw std::runtime_error(tmp.string() + ": write failed (disk full?)");
  }
  std::error_code ec;
  fs::rename(tmp, path, ec);
  if (ec) {
    fs::remove(tmp, ec);
    throw std::runtime_error(path.string() + ": cannot rename the temporary file into place");
  }
}

// zlib settings chosen by measurement on generated frames (size first, then time):
// noisy 16-bit depth compresses best and fastest with Z_RLE; shaded colour with
// Z_FILTERED at level 6 (level 9 is 5x slower for 5% less).
enum class PngKind { Color, Depth, Mask };

std::vector<unsigned char> encodePng(const cv::Mat& img, const std::string& what, PngKind kind) {
  std::vector<int> params;
  switch (kind) {
    case PngKind::Color:
      params = {cv::IMWRITE_PNG_COMPRESSION, 6, cv::IMWRITE_PNG_STRATEGY, cv::IMWRITE_PNG_STRATEGY_FILTERED};
      break;
    case PngKind::Depth:
      params = {cv::IMWRITE_PNG_COMPRESSION, 9, cv::IMWRITE_PNG_STRATEGY, cv::IMWRITE_PNG_STRATEGY_RLE};
      break;
    case PngKind::Mask:  // 1-bit PNG holding 0/1, like the dataset's masks
      params = {cv::IMWRITE_PNG_COMPRESSION, 6, cv::IMWRITE_PNG_STRATEGY, cv::IMWRITE_PNG_STRATEGY_DEFAULT,
                cv::IMWRITE_PNG_BILEVEL, 1};
      break;
  }
  std::vector<unsigned char> buf;
  if (!cv::imencode(".png", img, buf, params)) throw std::runtime_error(what + ": PNG encoding failed");
  return buf;
}

}  // namespace

std::vector<std::string> defaultCategories() {
  std::vector<std::string> names;
  for (const auto& c : designs()) names.push_back(c.first);
  return names;
}

std::vector<ObjectSpec> defaultCatalogue(std::uint64_t seed, int instances_per_category) {
  if (instances_per_category < 1)
    throw std::invalid_argument("synth::defaultCatalogue: instances_per_category must be >= 1, got " +
                                std::to_string(instances_per_category));
  std::vector<ObjectSpec> out;
  std::uint64_t index = 0;
  for (const auto& [category, list] : designs()) {
    for (int k = 0; k < instances_per_category; ++k, ++index) {
      const Design& d = list[static_cast<std::size_t>(k) % list.size()];
      // Instances beyond the designed ones: the designs again, 15% larger per round.
      const double round_scale = 1.0 + 0.15 * static_cast<double>(static_cast<std::size_t>(k) / list.size());
      core::SeededRng rng(core::deriveSeed(seed, index));
      auto jitter = [&](double amplitude) { return amplitude * (2 * rng.uniform() - 1); };
      const double scale = round_scale * (1 + jitter(0.04));
      ObjectSpec s;
      s.category = category;
      s.instance = k + 1;
      s.shape = d.shape;
      s.radius_m = d.radius * scale;
      s.height_m = d.height * scale * (1 + jitter(0.02));
      s.width_m = d.width * scale;
      s.depth_m = d.depth * scale;
      s.minor_radius_m = d.minor * scale;
      s.head_ratio = d.head_ratio;
      for (int c = 0; c < 3; ++c) {
        s.colour_rgb[c] = std::clamp(d.colour[c] + jitter(0.03), 0.0, 1.0);
        s.secondary_rgb[c] = std::clamp(d.secondary[c] + jitter(0.03), 0.0, 1.0);
      }
      s.texture = d.texture;
      s.texture_period_m = d.period * scale;
      s.texture_seed = rng.next();
      if (d.shape == Shape::Box) s.radius_m = 0.5 * std::max(s.width_m, s.depth_m);
      out.push_back(s);
    }
  }
  return out;
}

std::vector<ObjectSpec> selectedObjects(const GeneratorOptions& options) {
  const auto all = defaultCatalogue(options.seed, options.instances_per_category);
  if (options.categories.empty()) return all;
  const auto known = defaultCategories();
  for (const auto& c : options.categories)
    if (std::find(known.begin(), known.end(), c) == known.end()) {
      std::string list;
      for (const auto& k : known) list += (list.empty() ? "" : ", ") + k;
      throw std::invalid_argument("synth: unknown category \"" + c + "\" (known: " + list + ")");
    }
  std::vector<ObjectSpec> out;
  for (const auto& s : all)
    if (std::find(options.categories.begin(), options.categories.end(), s.category) != options.categories.end())
      out.push_back(s);
  return out;
}

std::uint64_t frameNoiseSeed(std::uint64_t seed, std::size_t object_index, int video, int frame) {
  std::uint64_t s = core::deriveSeed(seed ^ 0xa0761d6478bd642fULL, object_index);
  s = core::deriveSeed(s, static_cast<std::uint64_t>(video));
  return core::deriveSeed(s, static_cast<std::uint64_t>(frame));
}

double turntableAngle(int frame, int frames_per_revolution, std::size_t video_index) {
  return 360.0 * ((frame - 1) + static_cast<double>(video_index % 3) / 3.0) / frames_per_revolution;
}

GeneratorReport writeDataset(const std::string& root, const GeneratorOptions& options) {
  if (options.frames_per_revolution < 1)
    throw std::invalid_argument("synth::writeDataset: frames_per_revolution must be >= 1, got " +
                                std::to_string(options.frames_per_revolution));
  if (options.videos.empty()) throw std::invalid_argument("synth::writeDataset: no videos requested");
  for (const auto& v : options.videos)
    if (v.video < 0) throw std::invalid_argument("synth::writeDataset: video numbers must be >= 0");
  const auto objects = selectedObjects(options);
  // Object index in the full catalogue (stable noise seeds under a category filter).
  const auto all = defaultCatalogue(options.seed, options.instances_per_category);
  std::vector<std::size_t> catalogue_index;
  for (const auto& s : objects)
    for (std::size_t i = 0; i < all.size(); ++i)
      if (all[i].category == s.category && all[i].instance == s.instance) catalogue_index.push_back(i);

  struct Job {
    std::size_t object, video_index;
    int frame;
  };
  std::vector<Job> jobs;
  std::error_code ec;
  const fs::path base(root);
  if (fs::exists(base, ec) && !fs::is_directory(base, ec))
    throw std::runtime_error(root + ": exists and is not a directory");
  for (std::size_t o = 0; o < objects.size(); ++o) {
    const fs::path dir = base / objects[o].category / objects[o].instanceName();
    fs::create_directories(dir, ec);
    if (ec) throw std::runtime_error(dir.string() + ": cannot create directory (" + ec.message() + ")");
    // Leftovers of an interrupted run.
    for (const auto& e : fs::directory_iterator(dir, ec))
      if (e.path().extension() == ".tmp") fs::remove(e.path(), ec);
    for (std::size_t v = 0; v < options.videos.size(); ++v)
      for (int f = 1; f <= options.frames_per_revolution; ++f) {
        jobs.push_back({o, v, f});
        if (!options.overwrite) {
          const std::string stem = objects[o].instanceName() + "_" + std::to_string(options.videos[v].video) + "_" +
                                   std::to_string(f);
          const fs::path depth = dir / (stem + "_depthcrop.png");
          if (fs::exists(depth, ec))
            throw std::runtime_error(depth.string() + ": already exists (overwrite it with --force)");
        }
      }
  }

  std::atomic<std::size_t> bytes{0}, files{0};
  std::string error;
#pragma omp parallel for schedule(dynamic, 4)
  for (std::size_t j = 0; j < jobs.size(); ++j) {
    try {
      const Job& job = jobs[j];
      const ObjectSpec& spec = objects[job.object];
      const VideoSpec& video = options.videos[job.video_index];
      CameraPose pose;
      pose.distance_m = options.distance_m;
      pose.elevation_deg = video.elevation_deg;
      pose.turntable_deg = turntableAngle(job.frame, options.frames_per_revolution, job.video_index);
      const auto seed = frameNoiseSeed(options.seed, catalogue_index[job.object], video.video, job.frame);
      frames::RGBDFrame f = renderFrame(spec, pose, seed, options.render);
      const fs::path dir = base / spec.category / spec.instanceName();
      const std::string stem =
          spec.instanceName() + "_" + std::to_string(video.video) + "_" + std::to_string(job.frame);
      const fs::path crop = dir / (stem + "_crop.png"), depth = dir / (stem + "_depthcrop.png"),
                     mask = dir / (stem + "_maskcrop.png"), loc = dir / (stem + "_loc.txt");
      cv::Mat mask01 = f.mask / 255;  // the dataset's masks hold 0/1
      const auto b_crop = encodePng(f.color, crop.string(), PngKind::Color);
      const auto b_depth = encodePng(f.depth, depth.string(), PngKind::Depth);
      const auto b_mask = encodePng(mask01, mask.string(), PngKind::Mask);
      const std::string text = std::to_string(f.top_left.x + 1) + "," + std::to_string(f.top_left.y + 1) + "\n";
      const std::vector<unsigned char> b_loc(text.begin(), text.end());
      // Depth last: a frame is indexed by its depth file, so a frame whose depth exists
      // is complete.
      writeAtomically(crop, b_crop);
      writeAtomically(mask, b_mask);
      writeAtomically(loc, b_loc);
      writeAtomically(depth, b_depth);
      bytes += b_crop.size() + b_depth.size() + b_mask.size() + b_loc.size();
      files += 4;
    } catch (const std::exception& e) {
#pragma omp critical(kdes_synth_error)
      if (error.empty()) error = e.what();
    }
  }
  if (!error.empty()) throw std::runtime_error(error);
  GeneratorReport report;
  report.frames = jobs.size();
  report.files = files;
  report.bytes = bytes;
  return report;
}

}  // namespace kdes::synth
