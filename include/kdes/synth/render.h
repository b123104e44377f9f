#pragma once
// Synthetic RGB-D frames of simple objects on a turntable, rendered by analytic ray
// casting, in the crop format of the RGB-D Object Dataset (kdes::frames::RGBDFrame).
//
// Scene (world frame, metres): the table is the plane z = 0, z points up; the turntable
// centre is the origin. An object stands on the table with its vertical axis on the z
// axis and is turned by the turntable angle theta about z (object point p_o is at
// world R_z(theta) p_o). The camera looks at the point (0, 0, h/2), h = object height,
// from `distance_m` away, `elevation_deg` above the table plane, from the -y side:
//   camera centre C = (0, -d cos(e), h/2 + d sin(e)), optical axis towards (0, 0, h/2),
//   image x to the right (+x world), image y down. Camera frame as in
//   geometry/back_projection.h: X right, Y down, Z forward.
// Pixel (u, v) of the 640x480 frame (0-based, integer = pixel centre, the convention of
// geometry::backProject) sees the ray  Z-direction ((u - cx)/fx, (v - cy)/fy, 1).
//
// Per pixel: the nearest intersection of the ray with the object's primitives and the
// table plane gives depth z (along the optical axis), normal and surface point; colour is
// Lambertian + ambient shading of the textured albedo (the object casts shadows).
// Kinect-like depth model (RenderOptions): the Kinect measures disparity
// d = fx * b / z (b = projector-camera baseline) in 1/8 pixel steps; we add Gaussian
// noise (spatially correlated, as block matching makes it) to d and round it to 1/8 px,
// so the depth error has sigma(z) =
// noise_sigma_at_1m_mm * (z / 1 m)^2 and depth steps of z^2 / (8 fx b) (about 2.4 mm at
// 0.9 m, as in the dataset's depth PNGs); depth is then rounded to whole millimetres.
// Readings are dropped (0) where the surface is seen at a grazing angle, next to depth
// discontinuities, at random (rarely) and outside the sensor range.
// The crop is the bounding box of the object mask plus a margin, so it shows some table.
#include <Eigen/Geometry>
#include <cstdint>
#include <string>

#include "kdes/geometry/intrinsics.h"
#include "kdes/frames/rgbd_frame.h"

namespace kdes::synth {

/// \brief The primitive (or composite) a category is made of.
enum class Shape {
  Sphere,    ///< radius_m; centre at height radius_m
  Box,       ///< width_m (x) x depth_m (y) x height_m (z), resting on the table
  Cylinder,  ///< radius_m, height_m; closed top
  Cone,      ///< base radius_m on the table, apex at height_m
  Torus,     ///< ring lying flat: major radius radius_m, tube radius minor_radius_m
  Mug,       ///< open cylinder (radius_m, height_m, wall minor_radius_m) + torus handle
  Snowman,   ///< two stacked spheres: bottom radius_m, head radius_m * head_ratio
};

/// \brief Surface pattern of the albedo, in object coordinates (so it turns with the object).
enum class Texture {
  Plain,    ///< colour only
  Stripes,  ///< horizontal bands of colour / secondary_color, period texture_period_m
  Checker,  ///< checkerboard in (arc length around z, height), cell texture_period_m
  Noise,    ///< smooth value noise mixing colour and secondary_color, scale texture_period_m
};

/// \brief One object instance: its category name, geometry and appearance.
struct ObjectSpec {
  std::string category = "sphere";  ///< category folder name (no digits-only names)
  int instance = 1;                 ///< instance number (>= 1)
  /// \brief The primitive the object is made of (selects which sizes are used).
  Shape shape = Shape::Sphere;
  double radius_m = 0.05;        ///< see Shape
  double height_m = 0.10;        ///< see Shape (unused for Sphere, Torus, Snowman)
  double width_m = 0.08;         ///< Box only
  double depth_m = 0.08;         ///< Box only
  double minor_radius_m = 0.01;  ///< Torus tube radius; Mug wall thickness (handle tube = 1.2x)
  double head_ratio = 0.65;      ///< Snowman head radius / body radius
  double colour_rgb[3] = {0.8, 0.2, 0.2};     ///< albedo in [0, 1], R, G, B
  double secondary_rgb[3] = {0.9, 0.9, 0.9};  ///< second albedo of the texture
  /// \brief Surface pattern of the albedo.
  Texture texture = Texture::Plain;
  /// \brief Period / cell size / scale of the texture (m); must be positive unless Plain.
  double texture_period_m = 0.02;
  std::uint64_t texture_seed = 1;  ///< for Texture::Noise

  /// \brief Height of the object's top above the table (m).
  double objectHeight() const;
  /// \brief Radius of a sphere around the look-at point (0, 0, objectHeight()/2) containing it.
  /// \return the radius in metres.
  double boundingRadius() const;
  /// \brief Instance name as used by the dataset, "<category>_<instance>".
  std::string instanceName() const { return category + "_" + std::to_string(instance); }
};

/// \brief Where the camera is, relative to the object's turntable.
struct CameraPose {
  double distance_m = 0.9;     ///< camera centre to look-at point (0, 0, h/2)
  double elevation_deg = 45;   ///< angle of the viewing direction below the horizon
  double turntable_deg = 0;    ///< rotation of the object about the world z axis
};

/// \brief Sensor and crop model. Defaults: Kinect-like; set `ideal()` for a noise-free check.
struct RenderOptions {
  geometry::Intrinsics intrinsics;       ///< full frame 640x480, f = 570.3, centre (320, 240)
  double noise_sigma_at_1m_mm = 1.43;    ///< sigma(z) = this * (z/1m)^2 (Khoshelham & Elberink 2012)
  double baseline_m = 0.075;             ///< Kinect projector-camera baseline
  int disparity_subpixel = 8;            ///< disparity steps per pixel (Kinect: 1/8 px); 0 = off
  /// \brief Lattice spacing of the correlated disparity noise, in full-frame pixels.
  ///
  /// The Kinect matches windows, so neighbouring errors are correlated: the disparity
  /// noise is a smooth field (unit-variance Gaussians on a lattice of this spacing, in
  /// full-frame pixels, bilinearly interpolated and renormalised) plus white noise
  /// holding `white_noise_fraction` of the variance.
  double noise_correlation_px = 4.0;
  /// \brief Share of the disparity noise variance that is white (uncorrelated).
  double white_noise_fraction = 0.25;
  double grazing_cos = 0.12;             ///< drop when |cos(normal, ray)| < this (~83 deg)
  double grazing_soft_cos = 0.30;        ///< drop with probability rising to 1 below this
  double edge_jump_mm = 25.0;            ///< depth step that makes a depth edge
  double edge_drop_probability = 0.6;    ///< chance to drop a pixel next to a depth edge
  /// \brief Chance to drop any reading at random.
  double random_drop_probability = 0.002;
  double min_range_m = 0.4, max_range_m = 3.5;  ///< readings outside are 0
  double crop_margin_fraction = 0.10;    ///< margin = max(min_margin_px, fraction * bbox side)
  /// \brief Smallest crop margin in pixels (see crop_margin_fraction).
  int crop_min_margin_px = 5;
  bool add_noise = true;                 ///< Gaussian depth noise
  bool drop_readings = true;             ///< grazing / edge / random / range dropouts

  /// \brief No noise, no disparity steps, no dropouts (range limits kept): depth = true depth
  /// rounded to mm.
  /// \return the default options with add_noise, drop_readings off and disparity_subpixel = 0.
  static RenderOptions ideal() {
    RenderOptions o;
    o.add_noise = false;
    o.drop_readings = false;
    o.disparity_subpixel = 0;
    return o;
  }
};

/// \brief Renders one object into a crop-format frame, in memory.
///
/// The frame holds:
///   color CV_8UC3 (BGR), depth CV_16UC1 (mm, 0 = no reading), mask CV_8UC1 (0/255, the
///   object's pixels, whether or not they have a depth reading), top_left = crop
///   top-left in the 640x480 frame (0-based), has_location = true,
///   id = {spec.category, spec.instance, video 0, frame 0}.
/// Deterministic: the same arguments give the same frame, for any thread count.
/// \param spec the object.
/// \param pose camera distance, elevation and turntable angle.
/// \param noise_seed drives only the sensor noise and dropouts.
/// \param options sensor and crop model.
/// \return the rendered frame.
/// \throws std::invalid_argument for a bad spec or pose (non-positive sizes, distance
/// <= bounding radius (x1.05), elevation outside [0, 89] deg, non-finite turntable angle,
/// torus / mug wall too thick) or bad options (baseline, disparity_subpixel, intrinsics),
/// naming the field.
/// \throws std::runtime_error if the object does not project inside the frame.
frames::RGBDFrame renderFrame(const ObjectSpec& spec, const CameraPose& pose, std::uint64_t noise_seed,
                          const RenderOptions& options = RenderOptions());

/// \brief The rigid transform taking world points (see the scene description above) into the
/// camera frame of `pose` for this object: p_cam = worldToCamera(spec, pose) * p_world.
///
/// E.g. the centre of a Sphere is worldToCamera(...) * (0, 0, radius_m). No validation.
/// \param spec the object (its height sets the look-at point).
/// \param pose the camera pose.
/// \return camera-from-world isometry.
Eigen::Isometry3d worldToCamera(const ObjectSpec& spec, const CameraPose& pose);

/// \brief Lower-case name of a shape ("sphere", "box", ...); "?" for a value outside the enum.
const char* shapeName(Shape shape);
/// \brief Lower-case name of a texture ("plain", "stripes", ...); "?" for a value outside the enum.
const char* textureName(Texture texture);

}  // namespace kdes::synth
