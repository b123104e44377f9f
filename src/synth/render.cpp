// Analytic ray caster for the synthetic turntable scenes (see kdes/synth/render.h).
//
// Convex primitives (sphere, box, finite cylinder, cone) are intersected in closed form
// as a ray "span" [t0, t1] with the outward normals at entry and exit; the open mug body
// is the difference of two cylinders (span arithmetic); the torus and the mug handle
// are found by sphere tracing their exact signed distance inside a bounding box (a
// torus needs a quartic; sphere tracing an exact SDF never skips the first hit and is
// refined to 1e-6 m). Ray parameters are in units of the camera's Z coordinate: the
// camera ray direction is ((u - cx)/fx, (v - cy)/fy, 1), so t at a hit IS the depth.
#include "kdes/synth/render.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <vector>

#include "kdes/core/sampling.h"

namespace kdes::synth {
namespace {

using Vec3 = Eigen::Vector3d;
constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kPi = 3.14159265358979323846;

// ---------------------------------------------------------------------------------
// Spans: the part of a ray inside a convex solid.
struct Span {
  double t0 = -kInf, t1 = kInf;
  Vec3 n0 = Vec3::Zero(), n1 = Vec3::Zero();  // outward normals at entry and exit
  bool empty() const { return !(t0 < t1); }
};

Span emptySpan() {
  Span s;
  s.t0 = kInf;
  s.t1 = -kInf;
  return s;
}

Span intersectSpans(const Span& a, const Span& b) {
  Span s = a;
  if (b.t0 > s.t0) {
    s.t0 = b.t0;
    s.n0 = b.n0;
  }
  if (b.t1 < s.t1) {
    s.t1 = b.t1;
    s.n1 = b.n1;
  }
  return s;
}

// lo <= o[axis] + t d[axis] <= hi
Span slab(const Vec3& o, const Vec3& d, int axis, double lo, double hi) {
  Span s;
  if (std::abs(d[axis]) < 1e-15) {
    if (o[axis] < lo || o[axis] > hi) return emptySpan();
    return s;
  }
  const double ta = (lo - o[axis]) / d[axis], tb = (hi - o[axis]) / d[axis];
  Vec3 e = Vec3::Zero();
  e[axis] = 1.0;
  if (d[axis] > 0) {
    s.t0 = ta, s.n0 = -e, s.t1 = tb, s.n1 = e;
  } else {
    s.t0 = tb, s.n0 = e, s.t1 = ta, s.n1 = -e;
  }
  return s;
}

// Roots of a t^2 + b t + c, a != 0, ascending; false if none (numerically stable form).
bool solveQuadratic(double a, double b, double c, double& r0, double& r1) {
  const double disc = b * b - 4 * a * c;
  if (disc < 0) return false;
  const double q = -0.5 * (b + std::copysign(std::sqrt(disc), b));
  if (q == 0) {
    r0 = r1 = 0;
    return true;
  }
  r0 = q / a;
  r1 = c / q;
  if (r0 > r1) std::swap(r0, r1);
  return true;
}

Span sphereSpan(const Vec3& o, const Vec3& d, const Vec3& c, double r) {
  const Vec3 oc = o - c;
  double t0, t1;
  if (!solveQuadratic(d.squaredNorm(), 2 * oc.dot(d), oc.squaredNorm() - r * r, t0, t1)) return emptySpan();
  Span s;
  s.t0 = t0, s.t1 = t1;
  s.n0 = (oc + t0 * d) / r;
  s.n1 = (oc + t1 * d) / r;
  return s;
}

// Infinite cylinder x^2 + y^2 <= r^2 (axis z).
Span cylinderZSpan(const Vec3& o, const Vec3& d, double r) {
  const double a = d.x() * d.x() + d.y() * d.y();
  const double c = o.x() * o.x() + o.y() * o.y() - r * r;
  if (a < 1e-18) return c > 0 ? emptySpan() : Span();
  double t0, t1;
  if (!solveQuadratic(a, 2 * (o.x() * d.x() + o.y() * d.y()), c, t0, t1)) return emptySpan();
  Span s;
  s.t0 = t0, s.t1 = t1;
  const Vec3 p0 = o + t0 * d, p1 = o + t1 * d;
  s.n0 = Vec3(p0.x(), p0.y(), 0) / r;
  s.n1 = Vec3(p1.x(), p1.y(), 0) / r;
  return s;
}

Span finiteCylinderSpan(const Vec3& o, const Vec3& d, double r, double z0, double z1) {
  return intersectSpans(cylinderZSpan(o, d, r), slab(o, d, 2, z0, z1));
}

Span boxSpan(const Vec3& o, const Vec3& d, const Vec3& lo, const Vec3& hi) {
  Span s = slab(o, d, 0, lo.x(), hi.x());
  s = intersectSpans(s, slab(o, d, 1, lo.y(), hi.y()));
  return intersectSpans(s, slab(o, d, 2, lo.z(), hi.z()));
}

// Solid cone: base disc of radius r at z = 0, apex at z = h. Inside the double cone
// f = x^2 + y^2 - k^2 (h - z)^2 <= 0 (k = r/h), clipped to 0 <= z <= h.
Span coneSpan(const Vec3& o, const Vec3& d, double r, double h) {
  const double k2 = (r / h) * (r / h);
  const double w = h - o.z();
  const double a = d.x() * d.x() + d.y() * d.y() - k2 * d.z() * d.z();
  const double b = 2 * (o.x() * d.x() + o.y() * d.y() + k2 * w * d.z());
  const double c = o.x() * o.x() + o.y() * o.y() - k2 * w * w;
  auto sideNormal = [&](double t) {
    const Vec3 p = o + t * d;
    return Vec3(p.x(), p.y(), k2 * (h - p.z())).normalized();
  };
  Span pieces[2];
  int n = 0;
  double r0, r1;
  if (std::abs(a) < 1e-15) {
    if (std::abs(b) < 1e-15) {
      if (c > 0) return emptySpan();
      pieces[n++] = Span();
    } else {
      const double ts = -c / b;
      Span s;
      if (b > 0) s.t1 = ts, s.n1 = sideNormal(ts);
      else s.t0 = ts, s.n0 = sideNormal(ts);
      pieces[n++] = s;
    }
  } else if (a > 0) {
    if (!solveQuadratic(a, b, c, r0, r1)) return emptySpan();
    Span s;
    s.t0 = r0, s.n0 = sideNormal(r0), s.t1 = r1, s.n1 = sideNormal(r1);
    pieces[n++] = s;
  } else {
    if (!solveQuadratic(a, b, c, r0, r1)) {
      pieces[n++] = Span();  // the line stays inside the double cone
    } else {
      Span lower, upper;
      lower.t1 = r0, lower.n1 = sideNormal(r0);
      upper.t0 = r1, upper.n0 = sideNormal(r1);
      pieces[n++] = lower;
      pieces[n++] = upper;
    }
  }
  const Span z = slab(o, d, 2, 0.0, h);
  Span best = emptySpan();
  for (int i = 0; i < n; ++i) {
    const Span s = intersectSpans(pieces[i], z);
    if (!s.empty() && s.t0 < best.t0) best = s;
  }
  return best;
}

// First hit of the ray at t >= t_min on a span; false if none.
bool firstHit(const Span& s, double t_min, double& t, Vec3& n) {
  if (s.empty() || s.t1 < t_min) return false;
  if (s.t0 >= t_min) {
    t = s.t0, n = s.n0;
    return true;
  }
  return false;  // the camera is never inside an object
}

// First hit on A \ B (t >= t_min) for convex A and B. A ray starting inside A (a shadow
// ray leaving the inside of the mug) counts only where it leaves B into A's material.
bool firstHitDifference(const Span& a, const Span& b, double t_min, double& t, Vec3& n) {
  if (a.empty() || a.t1 < t_min) return false;
  const bool starts_inside = a.t0 < t_min;
  const double s = starts_inside ? t_min : a.t0;
  if (!b.empty() && s > b.t0 && s < b.t1) {
    // A's entry lies inside B: the solid starts where the ray leaves B, if still in A.
    if (b.t1 < a.t1) {
      t = b.t1, n = -b.n1;
      return true;
    }
    return false;
  }
  if (starts_inside) return false;
  t = a.t0, n = a.n0;
  return true;
}

// ---------------------------------------------------------------------------------
// Signed distances (exact for the torus; max() of exact distances is a lower bound,
// which is all sphere tracing needs).
double torusFlatSdf(const Vec3& p, double R, double a, double zc) {
  const double q = std::sqrt(p.x() * p.x() + p.y() * p.y()) - R;
  const double dz = p.z() - zc;
  return std::sqrt(q * q + dz * dz) - a;
}

struct MugGeometry {
  double r, h, wall, bottom;  // body
  double Rh, ah, hx, hz;      // handle ring (axis y) centred at (hx, 0, hz)
};

double handleSdf(const Vec3& p, const MugGeometry& m) {
  const double qx = p.x() - m.hx, qz = p.z() - m.hz;
  const double rho = std::sqrt(qx * qx + qz * qz) - m.Rh;
  const double torus = std::sqrt(rho * rho + p.y() * p.y()) - m.ah;
  const double outside_body = m.r - std::sqrt(p.x() * p.x() + p.y() * p.y());
  return std::max(torus, outside_body);
}

template <class Sdf>
bool sphereTrace(const Vec3& o, const Vec3& d, const Span& box, double t_min, const Sdf& sdf, double& t,
                 Vec3& n) {
  if (box.empty() || box.t1 < t_min) return false;
  const double len = d.norm();
  const Vec3 u = d / len;
  double s = std::max(box.t0, t_min) * len;  // distance along the unit ray
  const double s_end = box.t1 * len;
  for (int i = 0; i < 400 && s <= s_end; ++i) {
    const double dist = sdf(o + s * u);
    if (dist < 1e-6) {
      t = s / len;
      const Vec3 p = o + s * u;
      const double e = 1e-6;
      n = Vec3(sdf(p + Vec3(e, 0, 0)) - sdf(p - Vec3(e, 0, 0)), sdf(p + Vec3(0, e, 0)) - sdf(p - Vec3(0, e, 0)),
               sdf(p + Vec3(0, 0, e)) - sdf(p - Vec3(0, 0, e)))
              .normalized();
      return true;
    }
    s += dist;
  }
  return false;
}

// ---------------------------------------------------------------------------------
// The object in its own frame (turntable rotation undone).
class ObjectModel {
 public:
  explicit ObjectModel(const ObjectSpec& s) : spec_(s) {
    if (s.shape == Shape::Mug) {
      mug_.r = s.radius_m;
      mug_.h = s.height_m;
      mug_.wall = s.minor_radius_m;
      mug_.bottom = s.minor_radius_m;
      mug_.Rh = 0.28 * s.height_m;
      mug_.ah = 1.2 * s.minor_radius_m;
      mug_.hx = s.radius_m;
      mug_.hz = 0.5 * s.height_m;
    }
    if (s.shape == Shape::Snowman) {
      head_r_ = s.radius_m * s.head_ratio;
      head_z_ = 2 * s.radius_m + 0.7 * head_r_;
    }
  }

  // Nearest hit with t > t_min; n = outward normal (object frame).
  bool intersect(const Vec3& o, const Vec3& d, double t_min, double& t, Vec3& n) const {
    const ObjectSpec& s = spec_;
    switch (s.shape) {
      case Shape::Sphere:
        return firstHit(sphereSpan(o, d, Vec3(0, 0, s.radius_m), s.radius_m), t_min, t, n);
      case Shape::Box: {
        const Vec3 hi(0.5 * s.width_m, 0.5 * s.depth_m, s.height_m);
        return firstHit(boxSpan(o, d, Vec3(-hi.x(), -hi.y(), 0), hi), t_min, t, n);
      }
      case Shape::Cylinder:
        return firstHit(finiteCylinderSpan(o, d, s.radius_m, 0, s.height_m), t_min, t, n);
      case Shape::Cone:
        return firstHit(coneSpan(o, d, s.radius_m, s.height_m), t_min, t, n);
      case Shape::Torus: {
        const double R = s.radius_m, a = s.minor_radius_m;
        const Span box = boxSpan(o, d, Vec3(-R - a, -R - a, 0), Vec3(R + a, R + a, 2 * a));
        return sphereTrace(o, d, box, t_min, [&](const Vec3& p) { return torusFlatSdf(p, R, a, a); }, t, n);
      }
      case Shape::Mug: {
        const MugGeometry& m = mug_;
        bool hit = firstHitDifference(finiteCylinderSpan(o, d, m.r, 0, m.h),
                                      finiteCylinderSpan(o, d, m.r - m.wall, m.bottom, m.h + 1.0), t_min, t, n);
        const Span hbox = boxSpan(o, d, Vec3(m.r - 0.5 * m.wall, -m.ah, m.hz - m.Rh - m.ah),
                                  Vec3(m.hx + m.Rh + m.ah, m.ah, m.hz + m.Rh + m.ah));
        double th;
        Vec3 nh;
        if (sphereTrace(o, d, hbox, t_min, [&](const Vec3& p) { return handleSdf(p, m); }, th, nh) &&
            (!hit || th < t)) {
          t = th, n = nh, hit = true;
        }
        return hit;
      }
      case Shape::Snowman: {
        bool hit = firstHit(sphereSpan(o, d, Vec3(0, 0, s.radius_m), s.radius_m), t_min, t, n);
        double th;
        Vec3 nh;
        if (firstHit(sphereSpan(o, d, Vec3(0, 0, head_z_), head_r_), t_min, th, nh) && (!hit || th < t)) {
          t = th, n = nh, hit = true;
        }
        return hit;
      }
    }
    return false;
  }

 private:
  ObjectSpec spec_;
  MugGeometry mug_{};
  double head_r_ = 0, head_z_ = 0;
};

// ---------------------------------------------------------------------------------
// Appearance.
std::uint64_t hash3(std::int64_t x, std::int64_t y, std::int64_t z, std::uint64_t seed) {
  std::uint64_t h = seed ^ 0x9e3779b97f4a7c15ULL;
  h = core::deriveSeed(h, static_cast<std::uint64_t>(x));
  h = core::deriveSeed(h, static_cast<std::uint64_t>(y));
  return core::deriveSeed(h, static_cast<std::uint64_t>(z));
}

double latticeValue(std::int64_t x, std::int64_t y, std::int64_t z, std::uint64_t seed) {
  return static_cast<double>(hash3(x, y, z, seed) >> 11) * 0x1.0p-53;
}

// Smooth value noise in [0, 1]: trilinear interpolation (smoothstep weights) of hashed
// lattice values.
double valueNoise(const Vec3& p, std::uint64_t seed) {
  const double fx = std::floor(p.x()), fy = std::floor(p.y()), fz = std::floor(p.z());
  const auto ix = static_cast<std::int64_t>(fx), iy = static_cast<std::int64_t>(fy),
             iz = static_cast<std::int64_t>(fz);
  auto smooth = [](double t) { return t * t * (3 - 2 * t); };
  const double wx = smooth(p.x() - fx), wy = smooth(p.y() - fy), wz = smooth(p.z() - fz);
  double acc = 0;
  for (int c = 0; c < 8; ++c) {
    const int dx = c & 1, dy = (c >> 1) & 1, dz = (c >> 2) & 1;
    const double w = (dx ? wx : 1 - wx) * (dy ? wy : 1 - wy) * (dz ? wz : 1 - wz);
    acc += w * latticeValue(ix + dx, iy + dy, iz + dz, seed);
  }
  return acc;
}

Vec3 rgb(const double c[3]) { return Vec3(c[0], c[1], c[2]); }

Vec3 albedo(const ObjectSpec& s, const Vec3& p) {
  const Vec3 a = rgb(s.colour_rgb), b = rgb(s.secondary_rgb);
  const double period = s.texture_period_m;
  switch (s.texture) {
    case Texture::Plain:
      return a;
    case Texture::Stripes:
      return (static_cast<std::int64_t>(std::floor(p.z() / period)) & 1) ? b : a;
    case Texture::Checker: {
      const double ref = s.shape == Shape::Box ? 0.5 * std::max(s.width_m, s.depth_m) : s.radius_m;
      const double arc = std::atan2(p.y(), p.x()) * ref;
      const auto i = static_cast<std::int64_t>(std::floor(arc / period));
      const auto j = static_cast<std::int64_t>(std::floor(p.z() / period));
      return ((i + j) & 1) ? b : a;
    }
    case Texture::Noise: {
      const Vec3 q = p / period;
      const double v = 0.65 * valueNoise(q, s.texture_seed) + 0.35 * valueNoise(2.0 * q, s.texture_seed + 1);
      const double m = std::clamp((v - 0.3) / 0.4, 0.0, 1.0);
      return (1 - m) * a + m * b;
    }
  }
  return a;
}

constexpr double kTurntableRadius = 0.20;
const Vec3 kTurntableAlbedo(0.78, 0.78, 0.75);
const Vec3 kTableAlbedo(0.55, 0.45, 0.34);
const Vec3 kBackground(0.35, 0.36, 0.40);
constexpr double kAmbient = 0.30, kDiffuse = 0.75;
const Vec3 kLightDir = Vec3(0.35, -0.55, 1.0).normalized();  // world, towards the light

Eigen::Matrix3d rotZ(double deg) {
  return Eigen::AngleAxisd(deg * kPi / 180.0, Vec3::UnitZ()).toRotationMatrix();
}

void validate(const ObjectSpec& s, const CameraPose& pose, const RenderOptions& o) {
  auto positive = [&](double v, const char* name) {
    if (!(v > 0) || !std::isfinite(v))
      throw std::invalid_argument("synth::renderFrame: " + s.instanceName() + ": " + name +
                                  " must be positive, got " + std::to_string(v));
  };
  positive(s.radius_m, "radius_m");
  switch (s.shape) {
    case Shape::Box:
      positive(s.width_m, "width_m"), positive(s.depth_m, "depth_m"), positive(s.height_m, "height_m");
      break;
    case Shape::Cylinder:
    case Shape::Cone:
      positive(s.height_m, "height_m");
      break;
    case Shape::Torus:
      positive(s.minor_radius_m, "minor_radius_m");
      if (s.minor_radius_m >= s.radius_m)
        throw std::invalid_argument("synth::renderFrame: " + s.instanceName() +
                                    ": torus minor_radius_m must be below radius_m");
      break;
    case Shape::Mug:
      positive(s.height_m, "height_m"), positive(s.minor_radius_m, "minor_radius_m");
      if (s.minor_radius_m >= 0.5 * s.radius_m)
        throw std::invalid_argument("synth::renderFrame: " + s.instanceName() +
                                    ": mug wall minor_radius_m must be below radius_m / 2");
      break;
    case Shape::Snowman:
      positive(s.head_ratio, "head_ratio");
      break;
    case Shape::Sphere:
      break;
  }
  if (s.texture != Texture::Plain) positive(s.texture_period_m, "texture_period_m");
  if (!(pose.distance_m > 1.05 * s.boundingRadius()) || !std::isfinite(pose.distance_m))
    throw std::invalid_argument("synth::renderFrame: CameraPose.distance_m = " + std::to_string(pose.distance_m) +
                                " must exceed the object's bounding radius " + std::to_string(s.boundingRadius()));
  if (!(pose.elevation_deg >= 0 && pose.elevation_deg <= 89))
    throw std::invalid_argument("synth::renderFrame: CameraPose.elevation_deg = " +
                                std::to_string(pose.elevation_deg) + " must be in [0, 89]");
  if (!std::isfinite(pose.turntable_deg))
    throw std::invalid_argument("synth::renderFrame: CameraPose.turntable_deg must be finite");
  const auto& K = o.intrinsics;
  if (!(o.baseline_m > 0) || o.disparity_subpixel < 0)
    throw std::invalid_argument("synth::renderFrame: RenderOptions.baseline_m must be positive and disparity_subpixel >= 0");
  if (!(K.fx > 0) || !(K.fy > 0) || K.width <= 0 || K.height <= 0)
    throw std::invalid_argument("synth::renderFrame: RenderOptions.intrinsics must have positive focal lengths and size");
}

// Per-pixel random numbers: one stream per full-frame pixel, so the noise at a pixel does
// not depend on the crop or on the thread that renders it.
struct PixelRng {
  core::SeededRng rng;
  PixelRng(std::uint64_t seed, int u, int v, int width)
      : rng(core::deriveSeed(seed, static_cast<std::uint64_t>(v) * static_cast<std::uint64_t>(width) +
                                       static_cast<std::uint64_t>(u))) {}
  double uniform() { return rng.uniform(); }
  double gaussian() {  // Box-Muller
    const double u1 = 1.0 - rng.uniform(), u2 = rng.uniform();
    return std::sqrt(-2.0 * std::log(u1)) * std::cos(2 * kPi * u2);
  }
};

}  // namespace

// -----------------------------------------------------------------------------------
double ObjectSpec::objectHeight() const {
  switch (shape) {
    case Shape::Sphere:
      return 2 * radius_m;
    case Shape::Torus:
      return 2 * minor_radius_m;
    case Shape::Snowman:
      return 2 * radius_m + 1.7 * radius_m * head_ratio;
    default:
      return height_m;
  }
}

double ObjectSpec::boundingRadius() const {
  const double hz = 0.5 * objectHeight();
  switch (shape) {
    case Shape::Sphere:
      return radius_m;
    case Shape::Box:
      return 0.5 * std::sqrt(width_m * width_m + depth_m * depth_m + height_m * height_m);
    case Shape::Cylinder:
    case Shape::Cone:
      return std::sqrt(radius_m * radius_m + hz * hz);
    case Shape::Torus:
      return std::sqrt((radius_m + minor_radius_m) * (radius_m + minor_radius_m) + hz * hz);
    case Shape::Mug: {
      const double x = radius_m + 0.28 * height_m + 1.2 * minor_radius_m;
      return std::sqrt(x * x + hz * hz);
    }
    case Shape::Snowman: {
      const double hr = radius_m * head_ratio, head_z = 2 * radius_m + 0.7 * hr;
      return std::max(std::abs(radius_m - hz) + radius_m, std::abs(head_z - hz) + hr);
    }
  }
  return radius_m;
}

const char* shapeName(Shape shape) {
  switch (shape) {
    case Shape::Sphere: return "sphere";
    case Shape::Box: return "box";
    case Shape::Cylinder: return "cylinder";
    case Shape::Cone: return "cone";
    case Shape::Torus: return "torus";
    case Shape::Mug: return "mug";
    case Shape::Snowman: return "snowman";
  }
  return "?";
}

const char* textureName(Texture texture) {
  switch (texture) {
    case Texture::Plain: return "plain";
    case Texture::Stripes: return "stripes";
    case Texture::Checker: return "checker";
    case Texture::Noise: return "noise";
  }
  return "?";
}

Eigen::Isometry3d worldToCamera(const ObjectSpec& spec, const CameraPose& pose) {
  const double e = pose.elevation_deg * kPi / 180.0, d = pose.distance_m;
  const double hz = 0.5 * spec.objectHeight();
  const Vec3 C(0, -d * std::cos(e), hz + d * std::sin(e));
  const Vec3 Z(0, std::cos(e), -std::sin(e));  // optical axis, towards (0, 0, hz)
  const Vec3 X(1, 0, 0);
  const Vec3 Y = Z.cross(X);  // image down
  Eigen::Matrix3d R;
  R.row(0) = X.transpose();
  R.row(1) = Y.transpose();
  R.row(2) = Z.transpose();
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = R;
  T.translation() = -R * C;
  return T;
}

frames::RGBDFrame renderFrame(const ObjectSpec& spec, const CameraPose& pose, std::uint64_t noise_seed,
                          const RenderOptions& opt) {
  validate(spec, pose, opt);
  const geometry::Intrinsics& K = opt.intrinsics;
  const Eigen::Isometry3d cam_from_world = worldToCamera(spec, pose);
  const Eigen::Matrix3d world_from_cam_R = cam_from_world.linear().transpose();
  const Vec3 C = cam_from_world.inverse().translation();
  // Object frame = world turned back by the turntable angle.
  const Eigen::Matrix3d obj_from_world = rotZ(-pose.turntable_deg);
  const Eigen::Matrix3d world_from_obj = obj_from_world.transpose();
  const Vec3 C_obj = obj_from_world * C;
  const ObjectModel model(spec);
  const double hz = 0.5 * spec.objectHeight();
  const double rb = spec.boundingRadius();

  // The look-at point is on the optical axis: the object's image lies in a square around
  // (cx, cy) of half-size f tan(asin(rb / d)). Render that plus the largest margin.
  const double ang = std::asin(std::min(1.0, rb / pose.distance_m));
  const double half_px = std::max(K.fx, K.fy) * std::tan(ang);
  const int half = static_cast<int>(std::ceil(half_px * (1 + 2 * opt.crop_margin_fraction))) +
                   std::max(0, opt.crop_min_margin_px) + 3;
  const int rx0 = std::max(0, static_cast<int>(std::floor(K.cx)) - half);
  const int ry0 = std::max(0, static_cast<int>(std::floor(K.cy)) - half);
  const int rx1 = std::min(K.width - 1, static_cast<int>(std::ceil(K.cx)) + half);
  const int ry1 = std::min(K.height - 1, static_cast<int>(std::ceil(K.cy)) + half);
  if (rx0 > rx1 || ry0 > ry1) throw std::runtime_error("synth::renderFrame: object is outside the image frame");
  const int RW = rx1 - rx0 + 1, RH = ry1 - ry0 + 1;

  // Pass 1: true geometry and colour of every pixel of the region.
  std::vector<double> zt(static_cast<std::size_t>(RW) * RH, 0.0);  // true depth, 0 = no hit
  std::vector<double> cosg(zt.size(), 1.0);                        // |cos| normal vs ray
  std::vector<std::uint8_t> is_obj(zt.size(), 0);
  cv::Mat color(RH, RW, CV_8UC3);
  const Vec3 L_obj = obj_from_world * kLightDir;
  const Vec3 bc(0, 0, hz);

#pragma omp parallel for schedule(static)
  for (int r = 0; r < RH; ++r) {
    cv::Vec3b* crow = color.ptr<cv::Vec3b>(r);
    for (int c = 0; c < RW; ++c) {
      const int u = c + rx0, v = r + ry0;
      const Vec3 d_cam((u - K.cx) / K.fx, (v - K.cy) / K.fy, 1.0);
      const Vec3 d = world_from_cam_R * d_cam;
      const Vec3 d_obj = obj_from_world * d;
      double t_best = kInf;
      Vec3 n_w = Vec3::UnitZ(), albedo_v = kBackground;
      bool obj = false, hit = false;
      // Object (only rays that meet its bounding sphere).
      const Vec3 oc = C - bc;
      const double b = oc.dot(d), dd = d.squaredNorm();
      if (b * b - dd * (oc.squaredNorm() - rb * rb) >= 0) {
        double t;
        Vec3 n;
        if (model.intersect(C_obj, d_obj, 1e-6, t, n)) {
          t_best = t;
          n_w = world_from_obj * n;
          albedo_v = albedo(spec, C_obj + t * d_obj);
          obj = hit = true;
        }
      }
      // Table plane z = 0.
      if (d.z() < 0) {
        const double t = -C.z() / d.z();
        if (t > 0 && t < t_best) {
          t_best = t;
          n_w = Vec3::UnitZ();
          const Vec3 p = C + t * d;
          albedo_v = std::hypot(p.x(), p.y()) < kTurntableRadius ? kTurntableAlbedo : kTableAlbedo;
          obj = false;
          hit = true;
        }
      }
      Vec3 col = kBackground;
      if (hit) {
        double diffuse = std::max(0.0, n_w.dot(kLightDir));
        if (diffuse > 0) {  // shadow ray towards the light (only the object casts shadows)
          const Vec3 p_obj = C_obj + t_best * d_obj + 1e-5 * (obj_from_world * n_w);
          double ts;
          Vec3 ns;
          const Vec3 ocs = p_obj - Vec3(0, 0, hz);
          const double bs = ocs.dot(L_obj);
          if (bs * bs - (ocs.squaredNorm() - rb * rb) >= 0 && model.intersect(p_obj, L_obj, 1e-6, ts, ns))
            diffuse = 0;
        }
        col = albedo_v * (kAmbient + kDiffuse * diffuse);
        const std::size_t i = static_cast<std::size_t>(r) * RW + c;
        zt[i] = t_best;
        cosg[i] = std::abs(n_w.dot(d)) / std::sqrt(dd);
        is_obj[i] = obj ? 1 : 0;
      }
      for (int k = 0; k < 3; ++k)
        crow[c][2 - k] = static_cast<std::uint8_t>(std::lround(std::clamp(col[k], 0.0, 1.0) * 255.0));
    }
  }

  // Mask bounding box -> crop.
  int bx0 = RW, by0 = RH, bx1 = -1, by1 = -1;
  for (int r = 0; r < RH; ++r)
    for (int c = 0; c < RW; ++c)
      if (is_obj[static_cast<std::size_t>(r) * RW + c]) {
        bx0 = std::min(bx0, c), bx1 = std::max(bx1, c);
        by0 = std::min(by0, r), by1 = std::max(by1, r);
      }
  if (bx1 < 0) throw std::runtime_error("synth::renderFrame: " + spec.instanceName() + " is not visible in the frame");
  const int side = std::max(bx1 - bx0 + 1, by1 - by0 + 1);
  const int margin = std::max(opt.crop_min_margin_px, static_cast<int>(std::lround(opt.crop_margin_fraction * side)));
  const int cx0 = std::max(0, bx0 - margin), cy0 = std::max(0, by0 - margin);
  const int cx1 = std::min(RW - 1, bx1 + margin), cy1 = std::min(RH - 1, by1 + margin);
  const int CW = cx1 - cx0 + 1, CH = cy1 - cy0 + 1;

  // Pass 2: Kinect-like depth readings inside the crop.
  frames::RGBDFrame f;
  f.id.category = spec.category;
  f.id.instance = spec.instance;
  f.color = color(cv::Rect(cx0, cy0, CW, CH)).clone();
  f.depth = cv::Mat(CH, CW, CV_16UC1, cv::Scalar(0));
  f.mask = cv::Mat(CH, CW, CV_8UC1, cv::Scalar(0));
  f.top_left = cv::Point(rx0 + cx0, ry0 + cy0);
  f.has_location = true;
  const double jump = opt.edge_jump_mm * 1e-3;

  // Smooth part of the disparity noise: unit Gaussians on a lattice of spacing
  // noise_correlation_px anchored at full-frame pixel (0, 0), each from its own seeded
  // stream, so the field at a pixel depends on the seed and the pixel only.
  const double spacing = std::max(1.0, opt.noise_correlation_px);
  const int gx0 = static_cast<int>(std::floor((rx0 + cx0) / spacing));
  const int gy0 = static_cast<int>(std::floor((ry0 + cy0) / spacing));
  const int gx1 = static_cast<int>(std::floor((rx0 + cx1) / spacing)) + 1;
  const int gy1 = static_cast<int>(std::floor((ry0 + cy1) / spacing)) + 1;
  const int GW = gx1 - gx0 + 1, GH = gy1 - gy0 + 1;
  std::vector<double> lattice(static_cast<std::size_t>(GW) * GH);
  for (int j = 0; j < GH; ++j)
    for (int i = 0; i < GW; ++i) {
      PixelRng g(noise_seed ^ 0x3c6ef372fe94f82bULL, gx0 + i, gy0 + j, 1 << 16);
      lattice[static_cast<std::size_t>(j) * GW + i] = g.gaussian();
    }
  const double w_white = std::sqrt(std::clamp(opt.white_noise_fraction, 0.0, 1.0));
  const double w_smooth = std::sqrt(1.0 - w_white * w_white);
  auto smoothNoise = [&](int u, int v) {
    const double x = u / spacing - gx0, y = v / spacing - gy0;
    const int i = std::min(GW - 2, static_cast<int>(std::floor(x)));
    const int j = std::min(GH - 2, static_cast<int>(std::floor(y)));
    const double fx = x - i, fy = y - j;
    const double w[4] = {(1 - fx) * (1 - fy), fx * (1 - fy), (1 - fx) * fy, fx * fy};
    const double* l0 = &lattice[static_cast<std::size_t>(j) * GW + i];
    const double* l1 = l0 + GW;
    const double val = w[0] * l0[0] + w[1] * l0[1] + w[2] * l1[0] + w[3] * l1[1];
    // Renormalise to unit variance (the weights' squares sum to less than one).
    return val / std::sqrt(w[0] * w[0] + w[1] * w[1] + w[2] * w[2] + w[3] * w[3]);
  };

#pragma omp parallel for schedule(static)
  for (int r = 0; r < CH; ++r) {
    auto* drow = f.depth.ptr<std::uint16_t>(r);
    auto* mrow = f.mask.ptr<std::uint8_t>(r);
    const int rr = r + cy0;
    for (int c = 0; c < CW; ++c) {
      const int cc = c + cx0;
      const std::size_t i = static_cast<std::size_t>(rr) * RW + cc;
      mrow[c] = is_obj[i] ? 255 : 0;
      double z = zt[i];
      if (z <= 0) continue;
      PixelRng rng(noise_seed, cc + rx0, rr + ry0, K.width);
      const double g = w_white * rng.gaussian() + w_smooth * smoothNoise(cc + rx0, rr + ry0), u_graze = rng.uniform(), u_edge = rng.uniform(), u_rand = rng.uniform();
      if (opt.drop_readings) {
        const double cg = cosg[i];
        if (cg < opt.grazing_cos) continue;
        if (cg < opt.grazing_soft_cos &&
            u_graze < 0.5 * (opt.grazing_soft_cos - cg) / (opt.grazing_soft_cos - opt.grazing_cos))
          continue;
        // Depth edge: a 4-neighbour much nearer (this pixel is on the far side, where the
        // Kinect's projector casts its shadow) or much farther / without a surface.
        bool far_side = false, near_side = false;
        const int nb[4][2] = {{-1, 0}, {1, 0}, {0, -1}, {0, 1}};
        for (const auto& o : nb) {
          const int nr = rr + o[0], nc = cc + o[1];
          if (nr < 0 || nr >= RH || nc < 0 || nc >= RW) continue;
          const double zn = zt[static_cast<std::size_t>(nr) * RW + nc];
          if (zn > 0 && zn < z - jump) far_side = true;
          if (zn <= 0 || zn > z + jump) near_side = true;
        }
        const double p_edge =
            far_side ? opt.edge_drop_probability : (near_side ? 0.3 * opt.edge_drop_probability : 0.0);
        if (u_edge < p_edge) continue;
        if (u_rand < opt.random_drop_probability) continue;
      }
      // Disparity d = fx b / z; sigma_d = sigma_z(1 m) fx b / (1 m)^2 gives sigma_z(z) =
      // sigma_z(1 m) (z / 1 m)^2 to first order.
      if (opt.add_noise || opt.disparity_subpixel > 0) {
        const double fb = K.fx * opt.baseline_m;
        double disp = fb / z;
        if (opt.add_noise) disp += opt.noise_sigma_at_1m_mm * 1e-3 * fb * g;
        if (opt.disparity_subpixel > 0) disp = std::round(disp * opt.disparity_subpixel) / opt.disparity_subpixel;
        if (!(disp > 0)) continue;
        z = fb / disp;
      }
      if (z < opt.min_range_m || z > opt.max_range_m) continue;
      drow[c] = static_cast<std::uint16_t>(std::clamp<long>(std::lround(z * 1000.0), 1, 65535));
    }
  }
  return f;
}

}  // namespace kdes::synth
