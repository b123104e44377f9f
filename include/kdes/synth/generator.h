#pragma once
// A whole synthetic dataset in the RGB-D Object Dataset layout:
//   <root>/<category>/<category>_<instance>/<category>_<instance>_<video>_<frame>_{crop,
//   depthcrop,maskcrop}.png and _loc.txt
// crop: 8-bit RGB PNG; depthcrop: 16-bit grey PNG, mm, 0 = no reading; maskcrop: 8-bit
// grey PNG holding 0/1 (the real dataset's masks are 1-bit PNGs with 0/1; OpenCV's PNG
// writer cannot write 1-bit, and frames::loadFrame reads both the same way); _loc.txt:
// "x,y\n", 1-based, x = column, the crop's top-left in the 640x480 frame.
// Videos 1, 2, 4 are filmed at elevations 30, 45, 60 deg; each is one turntable
// revolution of frames_per_revolution frames, numbered from 1.
#include <cstdint>
#include <string>
#include <vector>

#include "kdes/synth/render.h"

namespace kdes::synth {

/// The default object catalogue: 7 categories (sphere, box, cylinder, cone, torus, mug,
/// snowman) x `instances_per_category` instances (at most 4 are designed; more repeat the
/// designs with other sizes). Instances of a category differ in size, proportions,
/// colour and texture; `seed` adds a small deterministic jitter (+-4% sizes, +-0.03 colour).
std::vector<ObjectSpec> defaultCatalogue(std::uint64_t seed, int instances_per_category = 3);

/// The category names of defaultCatalogue, in order.
std::vector<std::string> defaultCategories();

struct VideoSpec {
  int video = 1;              ///< dataset video number (1, 2, 4)
  double elevation_deg = 30;  ///< camera elevation
};

struct GeneratorOptions {
  std::uint64_t seed = 1;
  int frames_per_revolution = 12;
  int instances_per_category = 3;
  std::vector<std::string> categories;  ///< subset of defaultCategories(); empty = all
  std::vector<VideoSpec> videos = {{1, 30.0}, {2, 45.0}, {4, 60.0}};
  double distance_m = 1.0;  ///< camera to object centre (the dataset: about 1 m)
  RenderOptions render;
  bool overwrite = false;   ///< false: refuse (std::runtime_error) if a frame file exists
};

struct GeneratorReport {
  std::size_t frames = 0;
  std::size_t files = 0;
  std::size_t bytes = 0;
};

/// Seed of one frame's sensor noise: derived from options.seed, the object's position in
/// the catalogue, the video and the frame number (thread-order independent).
std::uint64_t frameNoiseSeed(std::uint64_t seed, std::size_t object_index, int video, int frame);

/// Turntable angle (deg) of frame `frame` (1-based) of a video: one revolution per
/// video, videos start a third of a step apart so no two videos see the same views.
double turntableAngle(int frame, int frames_per_revolution, std::size_t video_index);

/// Renders every frame of the catalogue and writes it under `root` (created if needed).
/// Each file is written to "<name>.tmp" and renamed, so an interrupted run leaves no
/// half-written PNG under a dataset name. Output is byte-identical for the same options
/// (frames are rendered in parallel with per-frame seeds). Throws std::invalid_argument
/// for bad options (unknown category, non-positive counts), std::runtime_error naming the
/// path for I/O failures or existing files when !overwrite.
GeneratorReport writeDataset(const std::string& root, const GeneratorOptions& options);

/// The catalogue entries writeDataset would render for `options` (after the category
/// filter), in order.
std::vector<ObjectSpec> selectedObjects(const GeneratorOptions& options);

}  // namespace kdes::synth
