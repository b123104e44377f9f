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

/// \brief The default object catalogue: 7 categories (sphere, box, cylinder, cone, torus, mug,
/// snowman) x `instances_per_category` instances.
///
/// At most 4 instances are designed; more repeat the
/// designs with other sizes. Instances of a category differ in size, proportions,
/// colour and texture.
/// \param seed adds a small deterministic jitter (+-4% sizes, +-0.03 colour).
/// \param instances_per_category instances of each category (>= 1).
/// \return the objects, category by category.
/// \throws std::invalid_argument when instances_per_category < 1.
std::vector<ObjectSpec> defaultCatalogue(std::uint64_t seed, int instances_per_category = 3);

/// \brief The category names of defaultCatalogue, in order.
std::vector<std::string> defaultCategories();

/// \brief One video of each object: its dataset number and camera elevation.
struct VideoSpec {
  int video = 1;              ///< dataset video number (1, 2, 4)
  double elevation_deg = 30;  ///< camera elevation
};

/// \brief What writeDataset() generates.
struct GeneratorOptions {
  /// \brief Seed of the catalogue jitter and of every frame's sensor noise.
  std::uint64_t seed = 1;
  /// \brief Frames per video (one turntable revolution), >= 1.
  int frames_per_revolution = 12;
  /// \brief Instances of each category (see defaultCatalogue()).
  int instances_per_category = 3;
  std::vector<std::string> categories;  ///< subset of defaultCategories(); empty = all
  /// \brief The videos rendered for every object (non-empty, numbers >= 0).
  std::vector<VideoSpec> videos = {{1, 30.0}, {2, 45.0}, {4, 60.0}};
  double distance_m = 1.0;  ///< camera to object centre (the dataset: about 1 m)
  /// \brief Sensor and crop model of every frame.
  RenderOptions render;
  bool overwrite = false;   ///< false: refuse (std::runtime_error) if a frame file exists
};

/// \brief What writeDataset() wrote.
struct GeneratorReport {
  /// \brief Number of frames rendered.
  std::size_t frames = 0;
  /// \brief Number of files written.
  std::size_t files = 0;
  /// \brief Total size of the files written, in bytes.
  std::size_t bytes = 0;
};

/// \brief Seed of one frame's sensor noise: derived from options.seed, the object's position in
/// the catalogue, the video and the frame number (thread-order independent).
/// \param seed GeneratorOptions::seed.
/// \param object_index the object's position in the catalogue.
/// \param video dataset video number.
/// \param frame frame number.
/// \return the noise_seed passed to renderFrame().
std::uint64_t frameNoiseSeed(std::uint64_t seed, std::size_t object_index, int video, int frame);

/// \brief Turntable angle (deg) of frame `frame` (1-based) of a video: one revolution per
/// video, videos start a third of a step apart so no two videos see the same views.
/// \param frame frame number, 1-based.
/// \param frames_per_revolution frames per video.
/// \param video_index position of the video in GeneratorOptions::videos.
/// \return the angle in degrees.
double turntableAngle(int frame, int frames_per_revolution, std::size_t video_index);

/// \brief Renders every frame of the catalogue and writes it under `root` (created if needed).
///
/// Each file is written to "<name>.tmp" and renamed, so an interrupted run leaves no
/// half-written PNG under a dataset name. Output is byte-identical for the same options
/// (frames are rendered in parallel with per-frame seeds).
/// \param root output folder, in the layout described above.
/// \param options what to generate.
/// \return counts of frames, files and bytes written.
/// \throws std::invalid_argument
/// for bad options (unknown category, non-positive counts, no videos, negative video
/// numbers).
/// \throws std::runtime_error naming the
/// path for I/O failures (root not a directory, folder creation, write, rename, PNG
/// encoding) or existing files when !overwrite; any error while rendering or writing a
/// frame (renderFrame()'s included) is rethrown as std::runtime_error with the first message.
GeneratorReport writeDataset(const std::string& root, const GeneratorOptions& options);

/// \brief The catalogue entries writeDataset would render for `options` (after the category
/// filter), in order.
/// \param options seed, instances_per_category and categories are used.
/// \return the selected objects.
/// \throws std::invalid_argument for an unknown category (the message lists the known
/// ones) or instances_per_category < 1.
std::vector<ObjectSpec> selectedObjects(const GeneratorOptions& options);

}  // namespace kdes::synth
