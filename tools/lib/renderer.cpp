// Copyright (c) 2026, fpga_depth_mapper authors. BSD-3-Clause.
#include "lib/renderer.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <ctime>
#include <fstream>
#include <iomanip>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <thread>

#include <Eigen/Geometry>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "fpga_depth_mapper/dataset.h"

namespace fdm {
namespace render {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// ---- deterministic hashing (splitmix64 finaliser) ----

inline uint64_t Mix64(uint64_t x) {
  x += 0x9E3779B97F4A7C15ULL;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ULL;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBULL;
  return x ^ (x >> 31);
}

inline uint64_t HashCell(int64_t i, int64_t j, uint64_t seed) {
  return Mix64(Mix64(seed ^ static_cast<uint64_t>(i)) + static_cast<uint64_t>(j));
}

/// Uniform in [0, 1) from the top 53 bits.
inline double ToUnit(uint64_t h) {
  return static_cast<double>(h >> 11) * (1.0 / 9007199254740992.0);
}

inline double Fade(double t) { return t * t * (3.0 - 2.0 * t); }

/// Value noise in [0, 1] on the integer lattice, smoothstep interpolated.
inline double ValueNoise(double x, double y, uint64_t seed) {
  const double fx = std::floor(x), fy = std::floor(y);
  const int64_t i = static_cast<int64_t>(fx), j = static_cast<int64_t>(fy);
  const double tx = Fade(x - fx), ty = Fade(y - fy);
  const uint64_t row0 = Mix64(seed ^ static_cast<uint64_t>(i));
  const uint64_t row1 = Mix64(seed ^ static_cast<uint64_t>(i + 1));
  const double v00 = ToUnit(Mix64(row0 + static_cast<uint64_t>(j)));
  const double v01 = ToUnit(Mix64(row0 + static_cast<uint64_t>(j + 1)));
  const double v10 = ToUnit(Mix64(row1 + static_cast<uint64_t>(j)));
  const double v11 = ToUnit(Mix64(row1 + static_cast<uint64_t>(j + 1)));
  const double a = v00 + (v10 - v00) * tx;
  const double b = v01 + (v11 - v01) * tx;
  return a + (b - a) * ty;
}

std::string Num(double v) {
  std::ostringstream s;
  s << std::setprecision(10) << v;
  return s.str();
}

void Require(bool ok, const std::string& what) {
  if (!ok) throw std::invalid_argument(what);
}

}  // namespace

// ================================================================ texture

ProceduralTexture::ProceduralTexture(const TextureParams& p) : params_(p) {
  Require(p.octaves >= 1 && p.octaves <= 12,
          "texture: octaves must be 1..12, got " + std::to_string(p.octaves));
  Require(p.finest_scale > 0 && std::isfinite(p.finest_scale),
          "texture: finest_scale must be > 0, got " + Num(p.finest_scale));
  Require(p.patch_cell > 0 && std::isfinite(p.patch_cell),
          "texture: patch_cell must be > 0, got " + Num(p.patch_cell));
  Require(p.persistence > 0 && p.persistence <= 2,
          "texture: persistence must be in (0, 2], got " + Num(p.persistence));
  double amplitude = p.noise_amplitude;
  double spacing = p.finest_scale * std::pow(2.0, p.octaves - 1);
  for (int o = 0; o < p.octaves; ++o) {
    octave_amplitude_.push_back(amplitude);
    octave_frequency_.push_back(1.0 / spacing);
    octave_seed_.push_back(Mix64(p.seed * 0x1000193ULL + static_cast<uint64_t>(o) + 17));
    amplitude *= p.persistence;
    spacing *= 0.5;
  }
  // Two layers of patch cells (coarse and fine), each rotated and offset by the seed.
  for (int k = 0; k < 2; ++k) {
    PatchLayer& l = layers_[k];
    l.seed = Mix64(p.seed * 31ULL + 1000ULL + static_cast<uint64_t>(k));
    l.cell = p.patch_cell * (k == 0 ? 1.0 : 0.31);
    const double angle = 2.0 * kPi * ToUnit(l.seed);
    l.cos_a = std::cos(angle);
    l.sin_a = std::sin(angle);
    l.offset_u = l.cell * ToUnit(Mix64(l.seed + 1));
    l.offset_v = l.cell * ToUnit(Mix64(l.seed + 2));
  }
}

namespace {
/// Weight of a detail of size `period` seen with a pixel footprint: 0 below
/// one footprint, 1 above two, smooth in between.
inline double BandWeight(double period, double footprint) {
  if (footprint <= 0) return 1.0;
  const double r = period / footprint - 1.0;
  return r <= 0 ? 0.0 : (r >= 1 ? 1.0 : Fade(r));
}
}  // namespace

double ProceduralTexture::Noise(double u, double v, double footprint) const {
  double n = 0;
  for (size_t o = 0; o < octave_amplitude_.size(); ++o) {
    const double f = octave_frequency_[o];
    const double w = BandWeight(1.0 / f, footprint);
    if (w == 0) break;  // octaves go from coarse to fine
    // A per-octave lattice offset keeps the octaves' lattice lines apart.
    const double off = 0.37 * static_cast<double>(o);
    n += w * octave_amplitude_[o] *
         (2.0 * ValueNoise(u * f + off, v * f - off, octave_seed_[o]) - 1.0);
  }
  return n;
}

double ProceduralTexture::Patches(double u, double v, double noise, double value,
                                  double footprint) const {
  // A cell holds at most one axis-aligned (in the cell frame) patch; the
  // fine layer is drawn over the coarse one.
  for (const PatchLayer& layer : layers_) {
    const uint64_t lseed = layer.seed;
    const double cell = layer.cell;
    const double ru = layer.cos_a * u - layer.sin_a * v + layer.offset_u;
    const double rv = layer.sin_a * u + layer.cos_a * v + layer.offset_v;
    const double fi = std::floor(ru / cell), fj = std::floor(rv / cell);
    const uint64_t h = HashCell(static_cast<int64_t>(fi), static_cast<int64_t>(fj), lseed);
    if (ToUnit(h) >= params_.patch_probability) continue;
    const double lu = ru - fi * cell, lv = rv - fj * cell;  // in [0, cell)
    const uint64_t h1 = Mix64(h + 1), h2 = Mix64(h + 2), h3 = Mix64(h + 3);
    const double x0 = cell * (0.03 + 0.37 * ToUnit(h1));
    const double x1 = cell * (0.6 + 0.37 * ToUnit(h2));
    const double y0 = cell * (0.03 + 0.37 * ToUnit(h3));
    const double y1 = cell * (0.6 + 0.37 * ToUnit(Mix64(h + 4)));
    if (lu < x0 || lu > x1 || lv < y0 || lv > y1) continue;
    const double c = params_.patch_contrast;
    const double a = params_.base + c * (2.0 * ToUnit(Mix64(h + 5)) - 1.0);
    double b = params_.base + c * (2.0 * ToUnit(Mix64(h + 6)) - 1.0);
    if (std::abs(b - a) < 0.4 * c) b = a + (a < params_.base ? 0.6 : -0.6) * c;
    const unsigned kind = static_cast<unsigned>(Mix64(h + 7) % 4);
    double p = a;
    if (kind == 1) {  // stripes along one cell axis
      const double period = cell * (0.05 + 0.12 * ToUnit(Mix64(h + 8)));
      const double coord = (Mix64(h + 9) & 1) ? lu : lv;
      p = (static_cast<int64_t>(std::floor(coord / period)) & 1) ? a : b;
      p = 0.5 * (a + b) + BandWeight(period, footprint) * (p - 0.5 * (a + b));
    } else if (kind == 2) {  // checker
      const double size = cell * (0.06 + 0.14 * ToUnit(Mix64(h + 8)));
      const int64_t k =
          static_cast<int64_t>(std::floor(lu / size)) + static_cast<int64_t>(std::floor(lv / size));
      p = (k & 1) ? a : b;
      p = 0.5 * (a + b) + BandWeight(size, footprint) * (p - 0.5 * (a + b));
    }
    value = p + 0.7 * noise;
  }
  return value;
}

double ProceduralTexture::Albedo(double u, double v, double footprint) const {
  const double noise = Noise(u, v, footprint);
  double a = Patches(u, v, noise, params_.base + noise, footprint);
  return std::min(0.98, std::max(0.02, a));
}

// ================================================================== scene

int Scene::AddTexture(const TextureParams& params) {
  textures_.emplace_back(params);
  return static_cast<int>(textures_.size()) - 1;
}

int Scene::AddObject(SceneObject o) {
  Require(o.texture >= 0 && o.texture < static_cast<int>(textures_.size()),
          "object '" + o.name + "': texture " + std::to_string(o.texture) + " does not exist (" +
              std::to_string(textures_.size()) + " textures)");
  objects_.push_back(std::move(o));
  return static_cast<int>(objects_.size()) - 1;
}

int Scene::AddRectangle(const std::string& name, const Rectangle& r, int texture) {
  Require(std::abs(r.u_axis.norm() - 1) < 1e-9 && std::abs(r.v_axis.norm() - 1) < 1e-9 &&
              std::abs(r.u_axis.dot(r.v_axis)) < 1e-9,
          "rectangle '" + name + "': axes must be unit and orthogonal");
  Require(r.u_size > 0 && r.v_size > 0 && r.origin.allFinite(),
          "rectangle '" + name + "': sizes must be positive, got " + Num(r.u_size) + " x " +
              Num(r.v_size));
  SceneObject o;
  o.kind = ShapeKind::kRectangle;
  o.rectangle = r;
  o.texture = texture;
  o.name = name;
  o.normal = r.u_axis.cross(r.v_axis);
  const Eigen::Vector3d a = r.origin, b = r.origin + r.u_size * r.u_axis,
                        c = r.origin + r.v_size * r.v_axis,
                        d = r.origin + r.u_size * r.u_axis + r.v_size * r.v_axis;
  o.aabb_min = a.cwiseMin(b).cwiseMin(c).cwiseMin(d);
  o.aabb_max = a.cwiseMax(b).cwiseMax(c).cwiseMax(d);
  return AddObject(std::move(o));
}

int Scene::AddBox(const std::string& name, const Box& b, int texture) {
  std::string why;
  Require(IsValidPose(b.box_to_world, &why), "box '" + name + "': " + why);
  Require((b.half_size.array() > 0).all(), "box '" + name + "': half sizes must be positive");
  SceneObject o;
  o.kind = ShapeKind::kBox;
  o.box = b;
  o.texture = texture;
  o.name = name;
  o.world_to_box = b.box_to_world.linear().transpose();
  o.aabb_min = Eigen::Vector3d::Constant(kInf);
  o.aabb_max = Eigen::Vector3d::Constant(-kInf);
  for (int k = 0; k < 8; ++k) {
    const Eigen::Vector3d c((k & 1) ? b.half_size.x() : -b.half_size.x(),
                            (k & 2) ? b.half_size.y() : -b.half_size.y(),
                            (k & 4) ? b.half_size.z() : -b.half_size.z());
    const Eigen::Vector3d w = b.box_to_world * c;
    o.aabb_min = o.aabb_min.cwiseMin(w);
    o.aabb_max = o.aabb_max.cwiseMax(w);
  }
  return AddObject(std::move(o));
}

int Scene::AddSphere(const std::string& name, const Sphere& s, int texture) {
  Require(s.radius > 0 && s.center.allFinite(),
          "sphere '" + name + "': radius must be positive, got " + Num(s.radius));
  SceneObject o;
  o.kind = ShapeKind::kSphere;
  o.sphere = s;
  o.texture = texture;
  o.name = name;
  o.aabb_min = s.center - Eigen::Vector3d::Constant(s.radius);
  o.aabb_max = s.center + Eigen::Vector3d::Constant(s.radius);
  return AddObject(std::move(o));
}

bool Scene::IntersectObject(int i, const Eigen::Vector3d& origin, const Eigen::Vector3d& dir,
                            double t_min, double* t_best, Hit* hit) const {
  const SceneObject& o = objects_[i];
  switch (o.kind) {
    case ShapeKind::kRectangle: {
      const Rectangle& r = o.rectangle;
      const Eigen::Vector3d& n = o.normal;
      const double denom = n.dot(dir);
      if (std::abs(denom) < 1e-12) return false;
      const double t = n.dot(r.origin - origin) / denom;
      if (!(t > t_min && t < *t_best)) return false;
      const Eigen::Vector3d q = origin + t * dir - r.origin;
      const double a = q.dot(r.u_axis), b = q.dot(r.v_axis);
      if (a < 0 || a > r.u_size || b < 0 || b > r.v_size) return false;
      *t_best = t;
      hit->t = t;
      hit->object = i;
      hit->face = 0;
      return true;
    }
    case ShapeKind::kBox: {
      const Eigen::Matrix3d& rt = o.world_to_box;
      const Eigen::Vector3d lo = rt * (origin - o.box.box_to_world.translation());
      const Eigen::Vector3d ld = rt * dir;
      double t_near = -kInf, t_far = kInf;
      int face = 0;
      for (int k = 0; k < 3; ++k) {
        const double inv = 1.0 / ld[k];
        const double t1 = (-o.box.half_size[k] - lo[k]) * inv;
        const double t2 = (o.box.half_size[k] - lo[k]) * inv;
        const double tl = std::min(t1, t2), th = std::max(t1, t2);
        if (tl > t_near) {
          t_near = tl;
          face = 2 * k + (t1 < t2 ? 0 : 1);  // entering the -h face when moving +
        }
        t_far = std::min(t_far, th);
      }
      if (!(t_near <= t_far) || !(t_near > t_min) || !(t_near < *t_best)) return false;
      *t_best = t_near;
      hit->t = t_near;
      hit->object = i;
      hit->face = face;
      return true;
    }
    case ShapeKind::kSphere: {
      const Eigen::Vector3d oc = origin - o.sphere.center;
      const double a = dir.squaredNorm();
      const double b = oc.dot(dir);
      const double c = oc.squaredNorm() - o.sphere.radius * o.sphere.radius;
      const double disc = b * b - a * c;
      if (disc < 0) return false;
      const double s = std::sqrt(disc);
      double t = (-b - s) / a;
      if (!(t > t_min)) t = (-b + s) / a;
      if (!(t > t_min && t < *t_best)) return false;
      *t_best = t;
      hit->t = t;
      hit->object = i;
      hit->face = 0;
      return true;
    }
  }
  return false;
}

bool Scene::Intersect(const Eigen::Vector3d& origin, const Eigen::Vector3d& dir, Hit* hit) const {
  double best = kInf;
  bool any = false;
  for (int i = 0; i < static_cast<int>(objects_.size()); ++i) {
    any |= IntersectObject(i, origin, dir, 1e-9, &best, hit);
  }
  return any;
}

SurfacePoint Scene::Surface(const Hit& hit, const Eigen::Vector3d& origin,
                            const Eigen::Vector3d& dir) const {
  const SceneObject& o = objects_[hit.object];
  SurfacePoint s;
  s.position = origin + hit.t * dir;
  switch (o.kind) {
    case ShapeKind::kRectangle: {
      const Rectangle& r = o.rectangle;
      const Eigen::Vector3d q = s.position - r.origin;
      s.u = q.dot(r.u_axis);
      s.v = q.dot(r.v_axis);
      s.normal = o.normal;
      break;
    }
    case ShapeKind::kBox: {
      const Eigen::Matrix3d& rot = o.box.box_to_world.linear();
      const Eigen::Vector3d l = rot.transpose() * (s.position - o.box.box_to_world.translation());
      const int k = hit.face / 2;
      const double sign = (hit.face & 1) ? 1.0 : -1.0;
      const int i = (k + 1) % 3, j = (k + 2) % 3;
      // Faces get disjoint texture regions so that they differ.
      s.u = l[i] + o.box.half_size[i] + 3.7 * hit.face;
      s.v = l[j] + o.box.half_size[j];
      s.normal = sign * rot.col(k);
      break;
    }
    case ShapeKind::kSphere: {
      const Eigen::Vector3d n = (s.position - o.sphere.center) / o.sphere.radius;
      const Eigen::Vector3d l = o.sphere.orientation.transpose() * n;
      int k = 0;
      if (std::abs(l[1]) > std::abs(l[k])) k = 1;
      if (std::abs(l[2]) > std::abs(l[k])) k = 2;
      const int i = (k + 1) % 3, j = (k + 2) % 3;
      const int face = 2 * k + (l[k] > 0 ? 1 : 0);
      const double inv = o.sphere.radius / std::abs(l[k]);
      s.u = l[i] * inv + 3.7 * face;
      s.v = l[j] * inv;
      s.normal = n;
      break;
    }
  }
  if (s.normal.dot(dir) > 0) s.normal = -s.normal;
  return s;
}

double Scene::Radiance(const SurfacePoint& p, int texture) const {
  double irradiance = lighting_.ambient +
                      lighting_.sun_power * std::max(0.0, p.normal.dot(lighting_.sun_direction));
  for (const PointLight& l : lighting_.point_lights) {
    const Eigen::Vector3d d = l.position - p.position;
    const double dist = d.norm();
    if (dist <= 0) continue;
    const double cosine = std::max(0.0, p.normal.dot(d) / dist);
    irradiance += l.power * cosine / (1.0 + (dist / l.range) * (dist / l.range));
  }
  return textures_[texture].Albedo(p.u, p.v, p.footprint) * irradiance;
}

// ============================================================= trajectory

Pose LookAlong(const Eigen::Vector3d& position, const Eigen::Vector3d& forward, double roll_deg) {
  const double n = forward.norm();
  Require(n > 1e-12 && forward.allFinite(), "LookAlong: zero or non-finite direction");
  const Eigen::Vector3d f = forward / n;
  Eigen::Vector3d r = f.cross(Eigen::Vector3d::UnitZ());
  Require(r.norm() > 1e-6, "LookAlong: direction is vertical");
  r.normalize();
  Eigen::Vector3d d = f.cross(r);
  const double roll = roll_deg * kPi / 180.0;
  const Eigen::Vector3d r2 = std::cos(roll) * r + std::sin(roll) * d;
  const Eigen::Vector3d d2 = -std::sin(roll) * r + std::cos(roll) * d;
  Pose pose = Pose::Identity();
  pose.linear().col(0) = r2;
  pose.linear().col(1) = d2;
  pose.linear().col(2) = f;
  pose.translation() = position;
  return pose;
}

namespace {
Eigen::Vector3d SumTerms(const std::vector<Sinusoid>& terms, double t) {
  Eigen::Vector3d s = Eigen::Vector3d::Zero();
  for (const Sinusoid& term : terms) {
    s += term.amplitude * std::sin(2.0 * kPi * t / term.period + term.phase);
  }
  return s;
}
}  // namespace

Pose Trajectory::At(double t) const {
  const Eigen::Vector3d p = position0 + velocity * t + SumTerms(position_terms, t);
  const Eigen::Vector3d angles = angles0 + SumTerms(angle_terms, t);
  Eigen::Vector3d forward;
  if (look_at) {
    forward = target0 + velocity * t + SumTerms(target_terms, t) - p;
  } else {
    const double yaw = angles[0] * kPi / 180.0, pitch = angles[1] * kPi / 180.0;
    forward = Eigen::Vector3d(std::cos(pitch) * std::cos(yaw), std::cos(pitch) * std::sin(yaw),
                              std::sin(pitch));
  }
  return LookAlong(p, forward, angles[2]);
}

// ================================================================= scenes

namespace {

/// Texture parameters for a surface of a scene with a given finest detail.
TextureParams Tex(uint64_t seed, uint64_t id, double base, double finest, double cell) {
  TextureParams p;
  p.seed = Mix64(seed * 1000003ULL + id);
  p.base = base;
  p.finest_scale = finest;
  p.patch_cell = cell;
  p.noise_amplitude = 0.13;
  p.persistence = 0.9;
  p.octaves = 5;
  p.patch_probability = 0.55;
  p.patch_contrast = 0.32;
  return p;
}

Rectangle Rect(const Eigen::Vector3d& origin, const Eigen::Vector3d& u, double us,
               const Eigen::Vector3d& v, double vs) {
  Rectangle r;
  r.origin = origin;
  r.u_axis = u;
  r.v_axis = v;
  r.u_size = us;
  r.v_size = vs;
  return r;
}

Box MakeBox(const Eigen::Vector3d& center, const Eigen::Vector3d& half, double yaw_deg) {
  Box b;
  b.box_to_world = Pose::Identity();
  b.box_to_world.linear() =
      Eigen::AngleAxisd(yaw_deg * kPi / 180.0, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  b.box_to_world.translation() = center;
  b.half_size = half;
  return b;
}

Sphere MakeSphere(const Eigen::Vector3d& center, double radius, uint64_t seed) {
  Sphere s;
  s.center = center;
  s.radius = radius;
  // A seeded orientation so that no cube-map seam lines up with the view.
  const double a = 2 * kPi * ToUnit(Mix64(seed + 11)), b = 2 * kPi * ToUnit(Mix64(seed + 12));
  s.orientation = (Eigen::AngleAxisd(a, Eigen::Vector3d::UnitZ()) *
                   Eigen::AngleAxisd(b, Eigen::Vector3d(1, 1, 0).normalized()))
                      .toRotationMatrix();
  return s;
}

Sinusoid Sin(double ax, double ay, double az, double period, double phase) {
  Sinusoid s;
  s.amplitude = Eigen::Vector3d(ax, ay, az);
  s.period = period;
  s.phase = phase;
  return s;
}

const Eigen::Vector3d kX = Eigen::Vector3d::UnitX();
const Eigen::Vector3d kY = Eigen::Vector3d::UnitY();
const Eigen::Vector3d kZ = Eigen::Vector3d::UnitZ();

/// Adds a table: top and four legs.
void AddTable(Scene* s, const std::string& name, const Eigen::Vector3d& top_center,
              const Eigen::Vector3d& top_half, int top_tex, int leg_tex) {
  s->AddBox(name + "_top", MakeBox(top_center, top_half, 0), top_tex);
  const double leg_h = (top_center.z() - top_half.z()) / 2;
  for (int k = 0; k < 4; ++k) {
    const double sx = (k & 1) ? 1 : -1, sy = (k & 2) ? 1 : -1;
    const Eigen::Vector3d c(top_center.x() + sx * (top_half.x() - 0.05),
                            top_center.y() + sy * (top_half.y() - 0.05), leg_h);
    s->AddBox(name + "_leg" + std::to_string(k),
              MakeBox(c, Eigen::Vector3d(0.025, 0.025, leg_h), 0), leg_tex);
  }
}

SceneSetup BuildDesk(uint64_t seed) {
  SceneSetup out;
  out.name = "desk";
  Scene& s = out.scene;
  const double f = 0.004, cell = 0.12;  // fine detail: 4 mm
  const int floor_t = s.AddTexture(Tex(seed, 1, 0.45, 2 * f, 2.5 * cell));
  const int wall_t = s.AddTexture(Tex(seed, 2, 0.6, 2 * f, 3 * cell));
  const int table_t = s.AddTexture(Tex(seed, 3, 0.5, f, cell));
  const int leg_t = s.AddTexture(Tex(seed, 4, 0.35, f, cell));
  std::vector<int> obj_t;
  for (int k = 0; k < 8; ++k) {
    obj_t.push_back(s.AddTexture(Tex(seed, 10 + k, 0.3 + 0.06 * k, f, 0.5 * cell)));
  }
  s.AddRectangle("floor", Rect({-2, -2, 0}, kX, 4, kY, 4), floor_t);
  s.AddRectangle("back_wall", Rect({-2, 1.1, 0}, kX, 4, kZ, 2.6), wall_t);
  s.AddRectangle("left_wall", Rect({-2, -2, 0}, kY, 3.1, kZ, 2.6), wall_t);
  s.AddRectangle("right_wall", Rect({2, -2, 0}, kY, 3.1, kZ, 2.6), wall_t);
  AddTable(&s, "table", {0, 0.15, 0.725}, {0.8, 0.45, 0.025}, table_t, leg_t);
  const double top = 0.75;
  s.AddBox("books", MakeBox({-0.45, 0.05, top + 0.03}, {0.12, 0.09, 0.03}, 15), obj_t[0]);
  s.AddBox("book_top", MakeBox({-0.44, 0.06, top + 0.075}, {0.1, 0.075, 0.015}, -10), obj_t[1]);
  s.AddBox("monitor", MakeBox({0.1, 0.47, top + 0.22}, {0.26, 0.025, 0.18}, -5), obj_t[2]);
  s.AddBox("monitor_stand", MakeBox({0.1, 0.5, top + 0.02}, {0.05, 0.03, 0.02}, -5), obj_t[3]);
  s.AddBox("cube", MakeBox({0.42, 0.0, top + 0.06}, {0.06, 0.06, 0.06}, 30), obj_t[4]);
  s.AddBox("bottle", MakeBox({-0.15, 0.3, top + 0.1}, {0.035, 0.035, 0.1}, 0), obj_t[5]);
  s.AddBox("keyboard", MakeBox({0.05, 0.08, top + 0.012}, {0.2, 0.07, 0.012}, 3), obj_t[6]);
  s.AddSphere("ball", MakeSphere({0.58, 0.3, top + 0.08}, 0.08, seed), obj_t[7]);
  s.AddSphere("small_ball", MakeSphere({-0.3, -0.17, top + 0.05}, 0.05, seed + 1), obj_t[3]);
  s.AddBox("bin", MakeBox({-1.0, 0.6, 0.2}, {0.15, 0.15, 0.2}, 20), obj_t[1]);
  Lighting& l = s.lighting();
  l.ambient = 0.45;
  l.sun_power = 0.3;
  PointLight lamp;
  lamp.position = Eigen::Vector3d(0.3 + 0.4 * ToUnit(Mix64(seed + 5)), -0.3, 1.9);
  lamp.power = 0.3;
  lamp.range = 2.0;
  l.point_lights.push_back(lamp);

  Trajectory& tr = out.trajectory;
  tr.position0 = Eigen::Vector3d(0, -0.85, 1.3);
  tr.position_terms = {Sin(0.4, 0, 0, 4.5, 0), Sin(0, 0.12, 0.08, 3.5, 1.0),
                       Sin(0.05, 0.05, 0.04, 2.7, 2.0)};
  tr.look_at = true;
  tr.target0 = Eigen::Vector3d(0, 0.2, 0.8);
  tr.target_terms = {Sin(0.15, 0.06, 0.04, 6.0, 2.5)};
  tr.angle_terms = {Sin(0, 0, 4.0, 5.0, 0.3)};
  out.description = "desk: table with boxes and spheres in front of a wall, depths 0.5-2 m";
  return out;
}

SceneSetup BuildRoom(uint64_t seed) {
  SceneSetup out;
  out.name = "room";
  Scene& s = out.scene;
  const double f = 0.008, cell = 0.25;
  const int floor_t = s.AddTexture(Tex(seed, 1, 0.45, f, 2 * cell));
  const int ceil_t = s.AddTexture(Tex(seed, 2, 0.7, f, 2 * cell));
  std::vector<int> wall_t;
  for (int k = 0; k < 4; ++k)
    wall_t.push_back(s.AddTexture(Tex(seed, 3 + k, 0.5 + 0.05 * k, f, cell)));
  std::vector<int> obj_t;
  for (int k = 0; k < 10; ++k) {
    obj_t.push_back(s.AddTexture(Tex(seed, 20 + k, 0.3 + 0.05 * k, 0.6 * f, 0.5 * cell)));
  }
  const double X = 3, Y = 2.5, H = 2.7;
  s.AddRectangle("floor", Rect({-X, -Y, 0}, kX, 2 * X, kY, 2 * Y), floor_t);
  s.AddRectangle("ceiling", Rect({-X, -Y, H}, kX, 2 * X, kY, 2 * Y), ceil_t);
  s.AddRectangle("wall_north", Rect({-X, Y, 0}, kX, 2 * X, kZ, H), wall_t[0]);
  s.AddRectangle("wall_south", Rect({-X, -Y, 0}, kX, 2 * X, kZ, H), wall_t[1]);
  s.AddRectangle("wall_east", Rect({X, -Y, 0}, kY, 2 * Y, kZ, H), wall_t[2]);
  s.AddRectangle("wall_west", Rect({-X, -Y, 0}, kY, 2 * Y, kZ, H), wall_t[3]);
  s.AddBox("cabinet", MakeBox({-1.5, 2.2, 0.5}, {0.6, 0.3, 0.5}, 0), obj_t[0]);
  s.AddSphere("vase", MakeSphere({-1.3, 2.2, 1.15}, 0.15, seed), obj_t[1]);
  s.AddBox("shelf", MakeBox({2.75, 0.5, 0.9}, {0.25, 0.7, 0.9}, 0), obj_t[2]);
  s.AddBox("shelf_box", MakeBox({2.45, 0.2, 1.9}, {0.12, 0.2, 0.1}, 0), obj_t[3]);
  s.AddBox("sofa", MakeBox({-2.55, -0.3, 0.25}, {0.45, 0.9, 0.25}, 0), obj_t[4]);
  s.AddBox("sofa_back", MakeBox({-2.88, -0.3, 0.6}, {0.12, 0.9, 0.35}, 0), obj_t[5]);
  AddTable(&s, "table", {1.0, 1.3, 0.72}, {0.5, 0.35, 0.03}, obj_t[6], obj_t[7]);
  s.AddBox("table_box", MakeBox({0.9, 1.35, 0.83}, {0.15, 0.1, 0.08}, 25), obj_t[8]);
  s.AddSphere("ball", MakeSphere({0.8, -1.7, 0.25}, 0.25, seed + 1), obj_t[9]);
  s.AddBox("picture_n", MakeBox({0.8, Y - 0.015, 1.6}, {0.4, 0.015, 0.3}, 0), obj_t[3]);
  s.AddBox("picture_e", MakeBox({X - 0.015, -1.3, 1.5}, {0.015, 0.5, 0.35}, 0), obj_t[5]);
  s.AddBox("picture_w", MakeBox({-X + 0.015, 1.2, 1.6}, {0.015, 0.45, 0.3}, 0), obj_t[8]);
  s.AddBox("chest", MakeBox({-0.6, 2.25, 0.3}, {0.35, 0.2, 0.3}, 0), obj_t[7]);
  s.AddBox("stool", MakeBox({-0.8, 0.5, 0.22}, {0.2, 0.2, 0.22}, 15), obj_t[2]);
  s.AddBox("armchair", MakeBox({1.7, -0.1, 0.3}, {0.35, 0.35, 0.3}, 30), obj_t[4]);
  s.AddSphere("floor_ball", MakeSphere({-0.1, 0.9, 0.15}, 0.15, seed + 2), obj_t[6]);
  Lighting& l = s.lighting();
  l.ambient = 0.45;
  l.sun_power = 0.25;
  PointLight a, b;
  a.position = Eigen::Vector3d(0.4 * ToUnit(Mix64(seed + 5)) - 0.2, 0, 2.5);
  a.power = 0.35;
  a.range = 3;
  b.position = Eigen::Vector3d(-1.5, 1.5, 2.5);
  b.power = 0.2;
  b.range = 2.5;
  l.point_lights = {a, b};

  Trajectory& tr = out.trajectory;
  tr.position0 = Eigen::Vector3d(0, -1.1, 1.45);
  tr.position_terms = {Sin(0.7, 0, 0, 10.0, 0), Sin(0, 0.35, 0, 7.0, 1.0),
                       Sin(0.03, 0.03, 0.05, 4.0, 0.3)};
  tr.angles0 = Eigen::Vector3d(90, -12, 0);
  tr.angle_terms = {Sin(40, 0, 0, 12.0, 0), Sin(6, 0, 0, 3.5, 1.3), Sin(0, 5, 0, 9.0, 1.0),
                    Sin(0, 0, 2, 6.0, 2.0)};
  out.description = "room: 6 x 5 x 2.7 m room with furniture, depths 1-6 m";
  return out;
}

SceneSetup BuildCorridor(uint64_t seed, double duration_s) {
  SceneSetup out;
  out.name = "corridor";
  Scene& s = out.scene;
  const double speed = 0.6;
  // The end wall stays within the 16-bit depth range for the whole run.
  const double x_end = speed * duration_s + 11.0;
  const double x_begin = -2.0;
  const double L = x_end - x_begin, W = 1.1, H = 2.6;
  const double f = 0.012, cell = 0.35;
  const int floor_t = s.AddTexture(Tex(seed, 1, 0.45, f, 2 * cell));
  const int ceil_t = s.AddTexture(Tex(seed, 2, 0.7, f, 2 * cell));
  const int left_t = s.AddTexture(Tex(seed, 3, 0.55, f, cell));
  const int right_t = s.AddTexture(Tex(seed, 4, 0.5, f, cell));
  const int end_t = s.AddTexture(Tex(seed, 5, 0.5, 0.5 * f, 0.5 * cell));
  std::vector<int> obj_t;
  for (int k = 0; k < 8; ++k) {
    obj_t.push_back(s.AddTexture(Tex(seed, 20 + k, 0.3 + 0.06 * k, 0.5 * f, 0.5 * cell)));
  }
  s.AddRectangle("floor", Rect({x_begin, -W, 0}, kX, L, kY, 2 * W), floor_t);
  s.AddRectangle("ceiling", Rect({x_begin, -W, H}, kX, L, kY, 2 * W), ceil_t);
  s.AddRectangle("wall_left", Rect({x_begin, W, 0}, kX, L, kZ, H), left_t);
  s.AddRectangle("wall_right", Rect({x_begin, -W, 0}, kX, L, kZ, H), right_t);
  s.AddRectangle("wall_end", Rect({x_end, -W, 0}, kY, 2 * W, kZ, H), end_t);
  s.AddRectangle("wall_begin", Rect({x_begin, -W, 0}, kY, 2 * W, kZ, H), end_t);
  int k = 0;
  for (double x = 1.2; x < x_end - 0.8; x += 2.5, ++k) {
    const double side = (k & 1) ? 1.0 : -1.0;
    const uint64_t h = Mix64(seed * 77ULL + static_cast<uint64_t>(k));
    const std::string id = std::to_string(k);
    s.AddBox("door" + id, MakeBox({x, side * (W - 0.02), 1.05}, {0.45, 0.03, 1.05}, 0),
             obj_t[k % 8]);
    s.AddBox("pillar" + id, MakeBox({x + 1.25, -side * (W - 0.12), H / 2}, {0.15, 0.12, H / 2}, 0),
             obj_t[(k + 3) % 8]);
    s.AddBox("lamp" + id, MakeBox({x + 0.6, 0, H - 0.03}, {0.35, 0.12, 0.03}, 0),
             obj_t[(k + 5) % 8]);
    s.AddBox("poster" + id,
             MakeBox({x + 0.6, -side * (W - 0.01), 1.5 + 0.2 * ToUnit(h)}, {0.3, 0.01, 0.4}, 0),
             obj_t[(k + 1) % 8]);
    if (ToUnit(Mix64(h + 1)) < 0.6) {
      const double bs = 0.15 + 0.15 * ToUnit(Mix64(h + 2));
      s.AddBox(
          "crate" + id,
          MakeBox({x + 1.7, side * (W - bs - 0.05), bs}, {bs, bs, bs}, 20 * ToUnit(Mix64(h + 3))),
          obj_t[(k + 2) % 8]);
    } else {
      s.AddSphere("ball" + id, MakeSphere({x + 1.7, side * (W - 0.3), 0.2}, 0.2, h),
                  obj_t[(k + 6) % 8]);
    }
  }
  Lighting& l = s.lighting();
  l.ambient = 0.5;
  l.sun_direction = Eigen::Vector3d(0.2, 0.35, 1.0).normalized();
  l.sun_power = 0.35;

  Trajectory& tr = out.trajectory;
  tr.position0 = Eigen::Vector3d(0, 0, 1.5);
  tr.velocity = Eigen::Vector3d(speed, 0, 0);
  tr.position_terms = {Sin(0, 0.15, 0.04, 5.0, 0), Sin(0, 0.05, 0.03, 2.3, 1.0)};
  tr.angles0 = Eigen::Vector3d(0, -2, 0);
  tr.angle_terms = {Sin(12, 0, 0, 6.0, 0.4), Sin(5, 0, 0, 2.5, 1.1), Sin(0, 3, 0, 4.1, 0.2),
                    Sin(0, 0, 2, 5.3, 0.7)};
  out.description = "corridor: " + Num(L) + " m corridor, 0.6 m/s forward, depths 1-13 m";
  return out;
}

}  // namespace

std::vector<std::string> SceneNames() { return {"desk", "room", "corridor"}; }

SceneSetup BuildScene(const std::string& name, uint64_t seed, double duration_s) {
  Require(std::isfinite(duration_s) && duration_s >= 0 && duration_s < 1e5,
          "scene duration must be in [0, 1e5) s, got " + Num(duration_s));
  if (name == "desk") return BuildDesk(seed);
  if (name == "room") return BuildRoom(seed);
  if (name == "corridor") return BuildCorridor(seed, duration_s);
  throw std::invalid_argument("unknown scene '" + name + "' (known: desk, room, corridor)");
}

// =============================================================== renderer

void RenderOptions::Validate() const {
  Require(supersample >= 1 && supersample <= 8,
          "supersample must be 1..8, got " + std::to_string(supersample));
  Require(std::isfinite(noise_sigma) && noise_sigma >= 0 && noise_sigma <= 100,
          "noise sigma must be in [0, 100] grey levels, got " + Num(noise_sigma));
  Require(std::isfinite(exposure_drift) && exposure_drift >= 0 && exposure_drift < 1,
          "exposure drift must be in [0, 1), got " + Num(exposure_drift));
  Require(motion_blur >= 1 && motion_blur <= 64,
          "motion blur sub-frames must be 1..64, got " + std::to_string(motion_blur));
  Require(std::isfinite(shutter_s) && shutter_s >= 0 && shutter_s <= 1,
          "shutter must be in [0, 1] s, got " + Num(shutter_s));
  Require(threads >= 1 && threads <= 256, "threads must be 1..256, got " + std::to_string(threads));
}

PinholeCamera DefaultCamera(int width, int height) {
  Require(
      width > 0 && height > 0 && width <= 16384 && height <= 16384,
      "image size must be 1..16384, got " + std::to_string(width) + "x" + std::to_string(height));
  PinholeCamera c;
  c.width = width;
  c.height = height;
  c.fx = c.fy = 525.0 * width / 640.0;
  c.cx = (width - 1) / 2.0;
  c.cy = (height - 1) / 2.0;
  return c;
}

struct Renderer::ScreenBounds {
  double x0 = 0, x1 = -1, y0 = 0, y1 = -1;  ///< empty (x0 > x1) if behind the camera
};

Renderer::Renderer(const Scene& scene, const PinholeCamera& camera, const RenderOptions& options)
    : scene_(scene), camera_(camera), options_(options) {
  camera_.Validate();
  Require(!camera_.HasDistortion(), "renderer camera must have no distortion");
  options_.Validate();
}

std::vector<std::vector<int>> Renderer::RowCandidates(const Pose& camera_to_world,
                                                      std::vector<ScreenBounds>* bounds) const {
  const Pose w2c = camera_to_world.inverse();
  const auto& objects = scene_.objects();
  bounds->assign(objects.size(), ScreenBounds());
  const double margin = 1.0;  // supersamples reach +-0.5 px; one more for safety
  for (size_t i = 0; i < objects.size(); ++i) {
    ScreenBounds& b = (*bounds)[i];
    b.x0 = b.y0 = kInf;
    b.x1 = b.y1 = -kInf;
    // Bounds of the projection of the bounding box clipped to z >= eps:
    // the clipped box is convex, its vertices are the corners in front and
    // the crossings of the edges with the plane z = eps.
    Eigen::Vector3d corners[8];
    for (int k = 0; k < 8; ++k) {
      corners[k] =
          w2c * Eigen::Vector3d((k & 1) ? objects[i].aabb_max.x() : objects[i].aabb_min.x(),
                                (k & 2) ? objects[i].aabb_max.y() : objects[i].aabb_min.y(),
                                (k & 4) ? objects[i].aabb_max.z() : objects[i].aabb_min.z());
    }
    auto add = [&](const Eigen::Vector3d& c) {
      const double u = camera_.fx * c.x() / c.z() + camera_.cx;
      const double v = camera_.fy * c.y() / c.z() + camera_.cy;
      b.x0 = std::min(b.x0, u - margin);
      b.x1 = std::max(b.x1, u + margin);
      b.y0 = std::min(b.y0, v - margin);
      b.y1 = std::max(b.y1, v + margin);
    };
    constexpr double kEps = 1e-4;
    for (int k = 0; k < 8; ++k) {
      if (corners[k].z() >= kEps) add(corners[k]);
      for (int bit = 1; bit < 8; bit <<= 1) {
        if (k & bit) continue;
        const Eigen::Vector3d& p = corners[k];
        const Eigen::Vector3d& q = corners[k | bit];
        if ((p.z() < kEps) != (q.z() < kEps)) {
          const double s = (kEps - p.z()) / (q.z() - p.z());
          Eigen::Vector3d c = p + s * (q - p);
          c.z() = kEps;
          add(c);
        }
      }
    }
  }
  std::vector<std::vector<int>> rows(camera_.height);
  for (int y = 0; y < camera_.height; ++y) {
    for (size_t i = 0; i < objects.size(); ++i) {
      const ScreenBounds& b = (*bounds)[i];
      if (b.y0 <= y + 0.5 && b.y1 >= y - 0.5 && b.x1 >= -0.5 && b.x0 <= camera_.width - 0.5) {
        rows[y].push_back(static_cast<int>(i));
      }
    }
  }
  return rows;
}

template <typename RowFn>
void Renderer::ForRows(RowFn fn) const {
  const int n = std::min(options_.threads, camera_.height);
  if (n <= 1) {
    for (int y = 0; y < camera_.height; ++y) fn(y);
    return;
  }
  std::vector<std::thread> workers;
  std::vector<std::exception_ptr> errors(n);
  for (int k = 0; k < n; ++k) {
    workers.emplace_back([&, k]() {
      try {
        for (int y = k; y < camera_.height; y += n) fn(y);
      } catch (...) {
        errors[k] = std::current_exception();
      }
    });
  }
  for (auto& w : workers) w.join();
  for (auto& e : errors) {
    if (e) std::rethrow_exception(e);
  }
}

cv::Mat Renderer::RenderDepth(const Pose& camera_to_world) const {
  std::vector<ScreenBounds> bounds;
  const auto rows = RowCandidates(camera_to_world, &bounds);
  cv::Mat depth(camera_.height, camera_.width, CV_32FC1);
  const Eigen::Matrix3d rot = camera_to_world.linear();
  const Eigen::Vector3d origin = camera_to_world.translation();
  ForRows([&](int y) {
    float* out = depth.ptr<float>(y);
    for (int x = 0; x < camera_.width; ++x) {
      const Eigen::Vector3d dc((x - camera_.cx) / camera_.fx, (y - camera_.cy) / camera_.fy, 1.0);
      const Eigen::Vector3d dir = rot * dc;
      double best = kInf;
      Hit hit;
      for (int i : rows[y]) {
        if (bounds[i].x0 > x + 0.5 || bounds[i].x1 < x - 0.5) continue;
        scene_.IntersectObject(i, origin, dir, 1e-9, &best, &hit);
      }
      out[x] = std::isfinite(best) ? static_cast<float>(best) : static_cast<float>(kNaN);
    }
  });
  return depth;
}

cv::Mat Renderer::RenderRadiance(const Pose& camera_to_world, int index) const {
  std::vector<ScreenBounds> bounds;
  const auto rows = RowCandidates(camera_to_world, &bounds);
  cv::Mat radiance(camera_.height, camera_.width, CV_32FC1);
  const Eigen::Matrix3d rot = camera_to_world.linear();
  const Eigen::Vector3d origin = camera_to_world.translation();
  const int K = options_.supersample;
  const uint64_t frame_seed =
      Mix64(Mix64(options_.seed ^ 0x5EEDULL) + static_cast<uint64_t>(index));
  ForRows([&](int y) {
    float* out = radiance.ptr<float>(y);
    std::vector<int> candidates;
    candidates.reserve(rows[y].size());
    for (int x = 0; x < camera_.width; ++x) {
      candidates.clear();
      for (int i : rows[y]) {
        if (bounds[i].x0 <= x + 0.5 && bounds[i].x1 >= x - 0.5) candidates.push_back(i);
      }
      const uint64_t pixel_seed =
          Mix64(frame_seed + static_cast<uint64_t>(y) * static_cast<uint64_t>(camera_.width) +
                static_cast<uint64_t>(x));
      double sum = 0;
      for (int s = 0; s < K * K; ++s) {
        double px = x, py = y;
        if (K > 1) {
          const uint64_t h = Mix64(pixel_seed + static_cast<uint64_t>(s));
          const double jx = static_cast<double>(h >> 40) / 16777216.0;
          const double jy = static_cast<double>((h >> 16) & 0xFFFFFF) / 16777216.0;
          px = x - 0.5 + ((s % K) + jx) / K;
          py = y - 0.5 + ((s / K) + jy) / K;
        }
        const Eigen::Vector3d dc((px - camera_.cx) / camera_.fx, (py - camera_.cy) / camera_.fy,
                                 1.0);
        const Eigen::Vector3d dir = rot * dc;
        double best = kInf;
        Hit hit;
        for (int i : candidates) scene_.IntersectObject(i, origin, dir, 1e-9, &best, &hit);
        if (hit.object < 0) continue;  // background is black
        SurfacePoint p = scene_.Surface(hit, origin, dir);
        // Pixel footprint on the surface: distance / f, stretched by the
        // obliquity (geometric mean of the two axes of the footprint).
        const double dir_norm = dir.norm();
        const double cosine = std::max(0.05, std::abs(p.normal.dot(dir)) / dir_norm);
        p.footprint = hit.t * dir_norm / (camera_.fx * std::sqrt(cosine));
        sum += scene_.Radiance(p, scene_.objects()[hit.object].texture);
      }
      out[x] = static_cast<float>(255.0 * sum / (K * K));
    }
  });
  return radiance;
}

double Renderer::Gain(double t) const {
  if (options_.exposure_drift == 0) return 1.0;
  const double p1 = 2 * kPi * ToUnit(Mix64(options_.seed + 101));
  const double p2 = 2 * kPi * ToUnit(Mix64(options_.seed + 102));
  const double drift =
      0.6 * std::sin(2 * kPi * t / 5.3 + p1) + 0.4 * std::sin(2 * kPi * t / 2.1 + p2);
  return 1.0 + options_.exposure_drift * drift;
}

RenderedFrame Renderer::Render(const Trajectory& trajectory, int index, double t) const {
  RenderedFrame f;
  f.camera_to_world = trajectory.At(t);
  f.depth = RenderDepth(f.camera_to_world);
  cv::Mat radiance;
  const int n = options_.motion_blur;
  if (n == 1) {
    radiance = RenderRadiance(f.camera_to_world, index);
  } else {
    radiance = cv::Mat::zeros(camera_.height, camera_.width, CV_32FC1);
    for (int k = 0; k < n; ++k) {
      const double tk = t + options_.shutter_s * (static_cast<double>(k) / (n - 1) - 0.5);
      radiance += RenderRadiance(trajectory.At(tk), index * n + k);
    }
    radiance /= n;
  }
  f.gain = Gain(t);
  f.image.create(camera_.height, camera_.width, CV_8UC1);
  const uint64_t noise_seed =
      Mix64(Mix64(options_.seed ^ 0xA015EULL) + static_cast<uint64_t>(index));
  for (int y = 0; y < camera_.height; ++y) {
    const float* in = radiance.ptr<float>(y);
    uint8_t* out = f.image.ptr<uint8_t>(y);
    for (int x = 0; x < camera_.width; ++x) {
      double v = in[x] * f.gain;
      if (options_.noise_sigma > 0) {
        const uint64_t h =
            Mix64(noise_seed + static_cast<uint64_t>(y) * static_cast<uint64_t>(camera_.width) +
                  static_cast<uint64_t>(x));
        const double u1 = (static_cast<double>(h >> 32) + 1.0) / 4294967297.0;  // (0, 1)
        const double u2 = static_cast<double>(h & 0xFFFFFFFFULL) / 4294967296.0;
        v += options_.noise_sigma * std::sqrt(-2.0 * std::log(u1)) * std::cos(2 * kPi * u2);
      }
      out[x] = static_cast<uint8_t>(std::min(255.0, std::max(0.0, std::round(v))));
    }
  }
  return f;
}

// ============================================================= statistics

double GradientShare(const cv::Mat& grey, double threshold) {
  Require(grey.type() == CV_8UC1,
          "GradientShare: need CV_8UC1, got type " + std::to_string(grey.type()));
  if (grey.rows < 3 || grey.cols < 3) return 0;
  size_t count = 0;
  const double t2 = threshold * threshold;
  for (int y = 1; y < grey.rows - 1; ++y) {
    const uint8_t* up = grey.ptr<uint8_t>(y - 1);
    const uint8_t* row = grey.ptr<uint8_t>(y);
    const uint8_t* down = grey.ptr<uint8_t>(y + 1);
    for (int x = 1; x < grey.cols - 1; ++x) {
      const double gx = 0.5 * (row[x + 1] - row[x - 1]);
      const double gy = 0.5 * (down[x] - up[x]);
      if (gx * gx + gy * gy > t2) ++count;
    }
  }
  return static_cast<double>(count) / (static_cast<double>(grey.rows - 2) * (grey.cols - 2));
}

cv::Mat ColorizeDepth(const cv::Mat& depth_m, double min_m, double max_m) {
  Require(depth_m.type() == CV_32FC1, "ColorizeDepth: need CV_32FC1");
  Require(max_m > min_m, "ColorizeDepth: need max > min");
  cv::Mat scaled(depth_m.size(), CV_8UC1);
  for (int y = 0; y < depth_m.rows; ++y) {
    const float* in = depth_m.ptr<float>(y);
    uint8_t* out = scaled.ptr<uint8_t>(y);
    for (int x = 0; x < depth_m.cols; ++x) {
      const double v = (in[x] - min_m) / (max_m - min_m);
      out[x] = std::isfinite(v)
                   ? static_cast<uint8_t>(std::round(255 * std::min(1.0, std::max(0.0, v))))
                   : 0;
    }
  }
  cv::Mat colour;
  cv::applyColorMap(scaled, colour, cv::COLORMAP_TURBO);
  for (int y = 0; y < depth_m.rows; ++y) {
    const float* in = depth_m.ptr<float>(y);
    for (int x = 0; x < depth_m.cols; ++x) {
      if (!std::isfinite(in[x])) colour.at<cv::Vec3b>(y, x) = cv::Vec3b(0, 0, 0);
    }
  }
  return colour;
}

// ============================================================ dataset job

void DatasetJob::Validate() const {
  BuildScene(scene, seed, 0);  // throws for an unknown scene
  Require(!out.empty(), "output folder must be given (--out)");
  Require(frames >= 1 && frames <= 1000000, "frames must be >= 1, got " + std::to_string(frames));
  Require(std::isfinite(fps) && fps > 0 && fps <= 10000,
          "fps must be in (0, 10000], got " + Num(fps));
  DefaultCamera(width, height);
  render.Validate();
  pose_noise.Validate();
}

void PoseNoise::Validate() const {
  auto check = [](const char* name, double v) {
    Require(std::isfinite(v) && v >= 0 && v < 90,
            std::string("pose noise ") + name + " must be finite, >= 0 and < 90, got " + Num(v));
  };
  check("jitter_rotation_deg", jitter_rotation_deg);
  check("jitter_translation_m", jitter_translation_m);
  check("drift_rotation_deg", drift_rotation_deg);
  check("drift_translation_m", drift_translation_m);
}

PoseNoiseGenerator::PoseNoiseGenerator(const PoseNoise& noise, uint64_t seed)
    : noise_(noise), state_(Mix64(seed ^ 0x9053A015EULL)) {
  noise.Validate();
}

double PoseNoiseGenerator::Gaussian() {
  // Box-Muller on a SplitMix-style hash sequence (platform independent).
  state_ = Mix64(state_ + 0x9E3779B97F4A7C15ULL);
  const uint64_t h = state_;
  const double u1 = (static_cast<double>(h >> 32) + 1.0) / 4294967297.0;  // (0, 1)
  const double u2 = static_cast<double>(h & 0xFFFFFFFFULL) / 4294967296.0;
  return std::sqrt(-2.0 * std::log(u1)) * std::cos(2 * kPi * u2);
}

Pose PoseNoiseGenerator::Apply(const Pose& exact, double dt) {
  const double deg = kPi / 180.0;
  auto vec = [this](double sigma) {
    Eigen::Vector3d v;
    for (int k = 0; k < 3; ++k) v[k] = sigma * Gaussian();
    return v;
  };
  const double s = std::sqrt(std::max(0.0, dt));
  drift_rotation_ += vec(noise_.drift_rotation_deg * deg * s);
  drift_translation_ += vec(noise_.drift_translation_m * s);
  const Eigen::Vector3d w = drift_rotation_ + vec(noise_.jitter_rotation_deg * deg);
  const Eigen::Vector3d t = drift_translation_ + vec(noise_.jitter_translation_m);
  Pose p = exact;
  const double angle = w.norm();
  if (angle > 0) p.linear() = exact.linear() * Eigen::AngleAxisd(angle, w / angle).toRotationMatrix();
  p.translation() = exact.translation() + t;
  return p;
}

namespace {

double RotationAngleDeg(const Pose& a, const Pose& b) {
  const Eigen::AngleAxisd aa((a.linear().transpose() * b.linear()).eval());
  return std::abs(aa.angle()) * 180.0 / kPi;
}

void WritePreview(const std::string& file, const std::string& title,
                  const std::vector<std::pair<int, RenderedFrame>>& frames, double dmin,
                  double dmax) {
  const int w = frames[0].second.image.cols, h = frames[0].second.image.rows;
  const double scale = std::min(1.0, 320.0 / w);
  const int tw = std::max(1, static_cast<int>(std::round(w * scale)));
  const int th = std::max(1, static_cast<int>(std::round(h * scale)));
  const int header = 28, legend = 40;
  cv::Mat sheet(header + 2 * th + legend, tw * static_cast<int>(frames.size()), CV_8UC3,
                cv::Scalar(40, 40, 40));
  cv::putText(sheet, title, {6, 19}, cv::FONT_HERSHEY_SIMPLEX, 0.5, cv::Scalar(255, 255, 255), 1,
              cv::LINE_AA);
  for (size_t k = 0; k < frames.size(); ++k) {
    cv::Mat grey, colour, depth_colour;
    cv::resize(frames[k].second.image, grey, {tw, th}, 0, 0, cv::INTER_AREA);
    cv::cvtColor(grey, colour, cv::COLOR_GRAY2BGR);
    cv::resize(ColorizeDepth(frames[k].second.depth, dmin, dmax), depth_colour, {tw, th}, 0, 0,
               cv::INTER_NEAREST);
    colour.copyTo(sheet(cv::Rect(static_cast<int>(k) * tw, header, tw, th)));
    depth_colour.copyTo(sheet(cv::Rect(static_cast<int>(k) * tw, header + th, tw, th)));
    cv::putText(sheet, "frame " + std::to_string(frames[k].first),
                {static_cast<int>(k) * tw + 4, header + 14}, cv::FONT_HERSHEY_SIMPLEX, 0.4,
                cv::Scalar(0, 255, 255), 1, cv::LINE_AA);
  }
  // Colour scale legend.
  const int lx = 10, ly = header + 2 * th + 8, lw = sheet.cols - 20, lh = 12;
  cv::Mat ramp(1, lw, CV_32FC1);
  for (int x = 0; x < lw; ++x)
    ramp.at<float>(0, x) = static_cast<float>(dmin + (dmax - dmin) * x / (lw - 1.0));
  cv::Mat bar;
  cv::resize(ColorizeDepth(ramp, dmin, dmax), bar, {lw, lh}, 0, 0, cv::INTER_NEAREST);
  bar.copyTo(sheet(cv::Rect(lx, ly, lw, lh)));
  std::ostringstream lo, hi;
  lo << std::fixed << std::setprecision(2) << dmin << " m";
  hi << std::fixed << std::setprecision(2) << dmax << " m (depth; black = unknown)";
  cv::putText(sheet, lo.str(), {lx, ly + lh + 14}, cv::FONT_HERSHEY_SIMPLEX, 0.4,
              cv::Scalar(255, 255, 255), 1, cv::LINE_AA);
  int base = 0;
  const cv::Size ts = cv::getTextSize(hi.str(), cv::FONT_HERSHEY_SIMPLEX, 0.4, 1, &base);
  cv::putText(sheet, hi.str(), {lx + lw - ts.width, ly + lh + 14}, cv::FONT_HERSHEY_SIMPLEX, 0.4,
              cv::Scalar(255, 255, 255), 1, cv::LINE_AA);
  bool ok = false;
  try {
    ok = cv::imwrite(file, sheet);
  } catch (const cv::Exception& e) {
    throw std::runtime_error(file + ": cannot write preview: " + e.what());
  }
  if (!ok) throw std::runtime_error(file + ": cannot write preview");
}

}  // namespace

DatasetSummary RenderDataset(const DatasetJob& job, std::ostream* progress) {
  job.Validate();
  const double duration = job.frames / job.fps;
  const SceneSetup setup = BuildScene(job.scene, job.seed, duration);
  const PinholeCamera camera = DefaultCamera(job.width, job.height);
  RenderOptions options = job.render;
  options.seed = job.seed;
  options.shutter_s = 0.5 / job.fps;
  const Renderer renderer(setup.scene, camera, options);

  std::ostringstream desc;
  desc << "fpga_depth_mapper render_dataset: scene " << job.scene << " seed " << job.seed << " "
       << job.width << "x" << job.height << " frames " << job.frames << " fps " << job.fps
       << " supersample " << options.supersample << " noise " << options.noise_sigma
       << " exposure-drift " << options.exposure_drift << " motion-blur " << options.motion_blur
       << "\n"
       << setup.description;
  if (job.pose_noise.Active()) {
    desc << "\npose noise on groundtruth.txt (exact poses in groundtruth_exact.txt): jitter "
         << job.pose_noise.jitter_rotation_deg << " deg " << job.pose_noise.jitter_translation_m
         << " m, drift " << job.pose_noise.drift_rotation_deg << " deg/sqrt(s) "
         << job.pose_noise.drift_translation_m << " m/sqrt(s) (sigma per axis)";
  }
  TumWriter writer(job.out, camera, desc.str());
  PoseNoiseGenerator pose_noise(job.pose_noise, job.seed);
  std::vector<TimedPose> exact_poses;

  DatasetSummary sum;
  sum.min_depth = kInf;
  sum.max_depth = -kInf;
  double render_seconds = 0, cpu_sum = 0, share_sum = 0, trans_sum = 0, rot_sum = 0;
  size_t unknown = 0;
  std::vector<std::pair<int, RenderedFrame>> preview;
  std::ostringstream gains;  // exposure.txt, written only with a gain drift
  const int mid = job.frames / 2, last = job.frames - 1;
  Pose previous = Pose::Identity();
  for (int i = 0; i < job.frames; ++i) {
    const double t = i / job.fps;
    const auto start = std::chrono::steady_clock::now();
    const std::clock_t cpu_start = std::clock();
    RenderedFrame frame = renderer.Render(setup.trajectory, i, t);
    const double cpu_seconds = static_cast<double>(std::clock() - cpu_start) / CLOCKS_PER_SEC;
    const double seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    render_seconds += seconds;
    cpu_sum += cpu_seconds;
    const double share = GradientShare(frame.image);
    share_sum += share;
    cv::Mat png_depth = frame.depth.clone();
    for (int y = 0; y < png_depth.rows; ++y) {
      float* d = png_depth.ptr<float>(y);
      for (int x = 0; x < png_depth.cols; ++x) {
        if (std::isfinite(d[x])) {
          sum.min_depth = std::min<double>(sum.min_depth, d[x]);
          sum.max_depth = std::max<double>(sum.max_depth, d[x]);
        }
        if (!std::isfinite(d[x]) || d[x] > kTumMaxDepth) {
          d[x] = static_cast<float>(kNaN);  // stored as 0 = unknown
          ++unknown;
        }
      }
    }
    if (i > 0) {
      trans_sum += (frame.camera_to_world.translation() - previous.translation()).norm();
      rot_sum += RotationAngleDeg(previous, frame.camera_to_world);
    }
    previous = frame.camera_to_world;
    Pose written = frame.camera_to_world;
    if (job.pose_noise.Active()) {
      written = pose_noise.Apply(frame.camera_to_world, i == 0 ? 0.0 : 1.0 / job.fps);
      exact_poses.push_back({job.start_time + t, frame.camera_to_world});
    }
    writer.AddFrame(job.start_time + t, frame.image, written, png_depth);
    gains << FormatTimestamp(job.start_time + t) << " " << std::setprecision(9) << frame.gain << "\n";
    if (progress) {
      *progress << "frame " << (i + 1) << "/" << job.frames << "  " << std::fixed
                << std::setprecision(3) << seconds << " s/frame (mean " << render_seconds / (i + 1)
                << ", cpu " << cpu_sum / (i + 1) << ")  gradient share " << std::setprecision(2)
                << share << std::endl;
    }
    if (!job.preview.empty() && (i == 0 || i == mid || i == last)) {
      preview.emplace_back(i, std::move(frame));
    }
  }
  writer.Close();
  if (job.pose_noise.Active()) {
    WriteTrajectory(job.out + "/groundtruth_exact.txt", exact_poses,
                    "fpga_depth_mapper render_dataset: the exact poses of the images (groundtruth.txt "
                    "carries pose noise)\ncamera-to-world of the optical frame");
  }
  if (options.exposure_drift > 0) {
    const std::string file = job.out + "/exposure.txt";
    std::ofstream out(file);
    out << "# exposure gain applied to each frame (timestamp gain)\n" << gains.str();
    if (!out.good()) throw std::runtime_error(file + ": cannot write");
  }
  sum.frames = job.frames;
  sum.seconds_per_frame = render_seconds / job.frames;
  sum.cpu_seconds_per_frame = cpu_sum / job.frames;
  sum.gradient_share = share_sum / job.frames;
  sum.unknown_depth_share = static_cast<double>(unknown) /
                            (static_cast<double>(job.frames) * camera.width * camera.height);
  if (job.frames > 1) {
    sum.mean_translation_per_frame = trans_sum / (job.frames - 1);
    sum.mean_rotation_per_frame = rot_sum / (job.frames - 1);
  }
  if (!std::isfinite(sum.min_depth)) sum.min_depth = sum.max_depth = 0;
  if (!job.preview.empty()) {
    std::ostringstream title;
    title << job.scene << " seed " << job.seed << "  " << job.width << "x" << job.height << "  "
          << job.frames << " frames";
    const double lo = std::floor(sum.min_depth * 10) / 10, hi = std::ceil(sum.max_depth * 10) / 10;
    WritePreview(job.preview, title.str(), preview, lo, hi > lo ? hi : lo + 1);
  }
  return sum;
}

}  // namespace render
}  // namespace fdm
