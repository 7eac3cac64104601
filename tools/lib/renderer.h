// Copyright (c) 2026, fpga_depth_mapper authors. BSD-3-Clause.
//
// Deterministic synthetic dataset renderer with exact ground truth (issue 2,
// item 3). Scenes are built from rectangles ("planes"), oriented boxes and
// spheres and are ray cast analytically on the CPU (no OpenGL). Surfaces carry
// procedural textures defined in surface coordinates (metres on the surface),
// so a surface point has the same albedo in every frame; shading is
// Lambertian (view independent), so brightness constancy holds exactly up to
// anti-aliasing, the optional sensor noise and the optional gain drift.
//
// Conventions: world z is up. A camera pose is camera-to-world of the OPTICAL
// frame (x right, y down, z forward), as in groundtruth.txt (DESIGN.md
// section 8). Pixel (x, y) has its centre at image coordinates (x, y); the ray
// of image point (u, v) has direction ((u - cx) / fx, (v - cy) / fy, 1) in the
// camera frame, so its ray parameter equals its z-depth. Ground-truth depth is
// the z-depth of the pixel-centre ray (never supersampled or blurred), NaN
// where the ray hits nothing.
#ifndef FPGA_DEPTH_MAPPER_TOOLS_LIB_RENDERER_H_
#define FPGA_DEPTH_MAPPER_TOOLS_LIB_RENDERER_H_

#include <cstdint>
#include <memory>
#include <ostream>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include "fpga_depth_mapper/camera.h"
#include "fpga_depth_mapper/pose.h"

namespace fdm {
namespace render {

// ---------------------------------------------------------------- textures

/// Parameters of a procedural albedo texture over surface coordinates (u, v)
/// in metres: multi-octave value noise (fine texture) plus two layers of
/// random sharp-edged patches (solid rectangles, stripes, checkers).
struct TextureParams {
  uint64_t seed = 1;
  double base = 0.5;               ///< mean albedo, 0..1
  double noise_amplitude = 0.1;    ///< albedo range of the coarsest octave
  double finest_scale = 0.01;      ///< m, lattice spacing of the finest octave
  int octaves = 5;                 ///< each coarser octave doubles the spacing
  double persistence = 0.8;        ///< amplitude ratio finer / coarser octave
  double patch_cell = 0.3;         ///< m, cell size of the coarse patch layer
  double patch_probability = 0.6;  ///< share of cells holding a patch
  double patch_contrast = 0.35;    ///< albedo spread of patch values
};

class ProceduralTexture {
 public:
  explicit ProceduralTexture(const TextureParams& params);
  /// Albedo in [0.02, 0.98] at surface coordinates (u, v), metres.
  /// `footprint` (m, the size of a pixel on the surface; 0 = infinitely
  /// fine) band-limits the texture: noise octaves and stripe / checker
  /// periods shorter than two footprints fade to their mean, so that
  /// supersampling is not left with detail far below a pixel (aliasing).
  double Albedo(double u, double v, double footprint = 0) const;
  const TextureParams& params() const { return params_; }

 private:
  double Noise(double u, double v, double footprint) const;
  double Patches(double u, double v, double noise, double base, double footprint) const;

  TextureParams params_;
  struct PatchLayer {
    uint64_t seed;
    double cell, cos_a, sin_a, offset_u, offset_v;
  };
  std::vector<double> octave_amplitude_, octave_frequency_;
  std::vector<uint64_t> octave_seed_;
  PatchLayer layers_[2];
};

// ------------------------------------------------------------------ scene

enum class ShapeKind { kRectangle, kBox, kSphere };

/// A two-sided rectangle: origin + a * u_axis + b * v_axis, 0 <= a <= u_size,
/// 0 <= b <= v_size; (a, b) are its surface coordinates.
struct Rectangle {
  Eigen::Vector3d origin = Eigen::Vector3d::Zero();
  Eigen::Vector3d u_axis = Eigen::Vector3d::UnitX();  ///< unit
  Eigen::Vector3d v_axis = Eigen::Vector3d::UnitY();  ///< unit, orthogonal to u_axis
  double u_size = 1, v_size = 1;
};

/// An oriented box: box_to_world maps box coordinates (centre at the origin,
/// faces at +-half_size) to the world.
struct Box {
  Pose box_to_world = Pose::Identity();
  Eigen::Vector3d half_size = Eigen::Vector3d::Constant(0.5);
};

/// A sphere; surface coordinates come from a cube map of the direction in
/// the sphere's own frame (orientation).
struct Sphere {
  Eigen::Vector3d center = Eigen::Vector3d::Zero();
  double radius = 0.5;
  Eigen::Matrix3d orientation = Eigen::Matrix3d::Identity();
};

struct SceneObject {
  ShapeKind kind = ShapeKind::kRectangle;
  Rectangle rectangle;
  Box box;
  Sphere sphere;
  int texture = 0;
  std::string name;
  Eigen::Vector3d aabb_min, aabb_max;  ///< world bounding box
  // Derived by Scene::Add*: rectangle normal, box world-to-box rotation.
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();
  Eigen::Matrix3d world_to_box = Eigen::Matrix3d::Identity();
};

struct PointLight {
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  double power = 0.5;  ///< irradiance factor at distance 0
  double range = 3.0;  ///< m, falloff 1 / (1 + (d / range)^2)
};

struct Lighting {
  double ambient = 0.45;
  Eigen::Vector3d sun_direction =
      Eigen::Vector3d(0.3, -0.5, 1.0).normalized();  ///< towards the light
  double sun_power = 0.35;
  std::vector<PointLight> point_lights;
};

/// The nearest intersection of a ray with the scene.
struct Hit {
  double t = 0;  ///< ray parameter (z-depth for camera rays)
  int object = -1;
  int face = 0;  ///< box face 0..5 (axis * 2 + (sign > 0))
};

/// Surface attributes at a hit.
struct SurfacePoint {
  Eigen::Vector3d position, normal;  ///< world; normal faces the ray
  double u = 0, v = 0;               ///< surface coordinates, metres
  double footprint = 0;              ///< m, pixel size on the surface (texture band limit)
};

class Scene {
 public:
  int AddTexture(const TextureParams& params);
  /// Each Add* validates its input (unit, orthogonal axes; positive sizes;
  /// existing texture) and throws std::invalid_argument naming the object.
  int AddRectangle(const std::string& name, const Rectangle& r, int texture);
  int AddBox(const std::string& name, const Box& b, int texture);
  int AddSphere(const std::string& name, const Sphere& s, int texture);

  Lighting& lighting() { return lighting_; }
  const Lighting& lighting() const { return lighting_; }
  const std::vector<SceneObject>& objects() const { return objects_; }
  const ProceduralTexture& texture(int i) const { return textures_[i]; }

  /// Intersects object `i` with origin + t * dir, t in (t_min, *t_best);
  /// on a hit lowers *t_best and fills hit.
  bool IntersectObject(int i, const Eigen::Vector3d& origin, const Eigen::Vector3d& dir,
                       double t_min, double* t_best, Hit* hit) const;
  /// Nearest hit over all objects (no culling).
  bool Intersect(const Eigen::Vector3d& origin, const Eigen::Vector3d& dir, Hit* hit) const;
  SurfacePoint Surface(const Hit& hit, const Eigen::Vector3d& origin,
                       const Eigen::Vector3d& dir) const;
  /// Albedo times Lambertian irradiance at a surface point (view independent
  /// apart from the band limit given by p.footprint).
  double Radiance(const SurfacePoint& p, int texture) const;

 private:
  int AddObject(SceneObject o);
  std::vector<ProceduralTexture> textures_;
  std::vector<SceneObject> objects_;
  Lighting lighting_;
};

// ------------------------------------------------------------- trajectory

/// One sinusoid per coordinate: amplitude * sin(2 pi t / period + phase).
struct Sinusoid {
  Eigen::Vector3d amplitude = Eigen::Vector3d::Zero();
  double period = 1;  ///< s
  double phase = 0;   ///< rad
};

/// A smooth camera trajectory: position p0 + velocity * t + sum of
/// sinusoids; orientation either looking at a target (target0 + velocity * t +
/// sum of sinusoids)
/// or from yaw / pitch (sums of sinusoids, degrees), plus a roll about the
/// optical axis. Yaw 0 looks along world +x, positive yaw turns left
/// (towards +y), positive pitch looks up.
struct Trajectory {
  Eigen::Vector3d position0 = Eigen::Vector3d::Zero();
  Eigen::Vector3d velocity = Eigen::Vector3d::Zero();
  std::vector<Sinusoid> position_terms;
  bool look_at = false;
  Eigen::Vector3d target0 = Eigen::Vector3d::UnitX();
  std::vector<Sinusoid> target_terms;
  /// (yaw, pitch, roll) in degrees: base + sum of sinusoids; with look_at
  /// only the roll is used.
  Eigen::Vector3d angles0 = Eigen::Vector3d::Zero();
  std::vector<Sinusoid> angle_terms;

  /// Camera-to-world pose of the optical frame at time t (s).
  Pose At(double t) const;
};

/// A pose from a camera position, a viewing direction (world) and a roll
/// (degrees) about it; world z is up. Throws std::invalid_argument if the
/// direction is (nearly) vertical or zero.
Pose LookAlong(const Eigen::Vector3d& position, const Eigen::Vector3d& forward, double roll_deg);

// ----------------------------------------------------------------- scenes

struct SceneSetup {
  std::string name;
  Scene scene;
  Trajectory trajectory;
  std::string description;
};

/// The scene names BuildScene accepts: desk, room, corridor.
std::vector<std::string> SceneNames();
/// Builds a named scene; textures (and light placement) depend on `seed`.
/// `duration_s` lets scenes with forward motion size themselves (corridor).
/// Throws std::invalid_argument for an unknown name or bad duration.
SceneSetup BuildScene(const std::string& name, uint64_t seed, double duration_s);

// --------------------------------------------------------------- renderer

struct RenderOptions {
  int supersample = 2;          ///< K: K x K jittered samples per pixel (1 = pixel centre only)
  double noise_sigma = 0;       ///< Gaussian sensor noise, grey levels
  double exposure_drift = 0;    ///< relative gain amplitude A: gain = 1 + A * drift(t)
  int motion_blur = 1;          ///< sub-frame poses averaged (1 = off)
  double shutter_s = 1.0 / 60;  ///< exposure time spanned by the motion-blur sub-frames, s
  int threads = 1;              ///< row-parallel threads
  uint64_t seed = 1;            ///< seeds jitter and noise

  /// Throws std::invalid_argument naming the bad value.
  void Validate() const;
};

/// The default camera of the renderer: fx = fy = 525 * width / 640, principal
/// point at the image centre ((width - 1) / 2, (height - 1) / 2), no distortion.
PinholeCamera DefaultCamera(int width, int height);

struct RenderedFrame {
  cv::Mat image;  ///< CV_8UC1
  cv::Mat depth;  ///< CV_32FC1, metres, NaN where nothing is hit
  Pose camera_to_world = Pose::Identity();
  double gain = 1;  ///< exposure gain applied
};

class Renderer {
 public:
  Renderer(const Scene& scene, const PinholeCamera& camera, const RenderOptions& options);

  /// Frame `index` at time t of a trajectory (motion blur samples the
  /// trajectory over the shutter interval centred at t; the ground-truth pose
  /// and depth are those at t).
  RenderedFrame Render(const Trajectory& trajectory, int index, double t) const;
  /// Linear intensity (CV_32FC1, grey levels before gain, noise and
  /// quantisation) of one pose, K x K supersampled; `index` seeds the jitter.
  cv::Mat RenderRadiance(const Pose& camera_to_world, int index) const;
  /// Ground-truth z-depth of the pixel-centre rays (CV_32FC1, NaN = miss).
  cv::Mat RenderDepth(const Pose& camera_to_world) const;
  /// Exposure gain at time t (1 when exposure_drift is 0).
  double Gain(double t) const;

  const PinholeCamera& camera() const { return camera_; }

 private:
  struct ScreenBounds;
  std::vector<std::vector<int>> RowCandidates(const Pose& camera_to_world,
                                              std::vector<ScreenBounds>* bounds) const;
  template <typename PixelFn>
  void ForRows(PixelFn fn) const;

  const Scene& scene_;
  PinholeCamera camera_;
  RenderOptions options_;
};

// ------------------------------------------------------------- statistics

/// Share of interior pixels whose gradient magnitude, from LSD-SLAM-style
/// central differences 0.5 * (I(x+1) - I(x-1)), exceeds `threshold` grey levels.
double GradientShare(const cv::Mat& grey, double threshold = 5.0);

/// Colour preview of a depth map (CV_8UC3), NaN black, scale [min_m, max_m].
cv::Mat ColorizeDepth(const cv::Mat& depth_m, double min_m, double max_m);

// ------------------------------------------------------------- pose noise

/// Noise on the poses written to groundtruth.txt (the images stay exact), as
/// a motion-capture system (independent jitter per frame) or an odometry
/// (slow random-walk drift) would deliver them. Each sigma is per axis: the
/// rotation noise is exp([w]x) with w ~ N(0, sigma^2 I) (degrees), applied in
/// the camera frame; the translation noise is added to the camera centre.
struct PoseNoise {
  double jitter_rotation_deg = 0;   ///< sigma of the independent per-frame rotation error
  double jitter_translation_m = 0;  ///< sigma of the independent per-frame translation error
  double drift_rotation_deg = 0;    ///< random walk: sigma of the increment over 1 s, deg/sqrt(s)
  double drift_translation_m = 0;   ///< random walk: m/sqrt(s)
  bool Active() const {
    return jitter_rotation_deg > 0 || jitter_translation_m > 0 || drift_rotation_deg > 0 ||
           drift_translation_m > 0;
  }
  /// Throws std::invalid_argument naming the bad value (negative or not finite).
  void Validate() const;
};

/// Deterministic noise sequence (seeded): Apply(exact, dt) returns the noisy
/// pose of the next frame, dt seconds after the previous one.
class PoseNoiseGenerator {
 public:
  PoseNoiseGenerator(const PoseNoise& noise, uint64_t seed);
  Pose Apply(const Pose& exact, double dt);

 private:
  double Gaussian();
  PoseNoise noise_;
  uint64_t state_;
  Eigen::Vector3d drift_rotation_ = Eigen::Vector3d::Zero();  // rad
  Eigen::Vector3d drift_translation_ = Eigen::Vector3d::Zero();
};

// ----------------------------------------------------------- dataset job

struct DatasetJob {
  std::string scene = "room";
  std::string out;  ///< output folder (TUM layout)
  int frames = 60;
  double fps = 30;
  /// Timestamp of the first frame, s. Positive, as ROS time 0 means "latest"
  /// for tf and cannot be recorded in a bag.
  double start_time = 1.0;
  uint64_t seed = 1;
  int width = 640, height = 480;
  RenderOptions render;
  /// Noise on the written groundtruth.txt; when active, the exact poses go
  /// to groundtruth_exact.txt beside it.
  PoseNoise pose_noise;
  std::string preview;  ///< PNG path of a contact sheet, empty = none

  void Validate() const;
};

struct DatasetSummary {
  int frames = 0;
  double seconds_per_frame = 0;           ///< mean wall time of rendering (no I/O)
  double cpu_seconds_per_frame = 0;       ///< mean process CPU time of rendering (all threads)
  double gradient_share = 0;              ///< mean over frames, threshold 5
  double min_depth = 0, max_depth = 0;    ///< over all valid ground-truth pixels, m
  double unknown_depth_share = 0;         ///< NaN or beyond the 16-bit PNG range
  double mean_translation_per_frame = 0;  ///< m
  double mean_rotation_per_frame = 0;     ///< deg
};

/// Renders `job.frames` frames and writes them through fdm::TumWriter (plus
/// exposure.txt, "timestamp gain" per frame, when there is a gain drift);
/// prints one progress line per frame to `progress` (may be null).
DatasetSummary RenderDataset(const DatasetJob& job, std::ostream* progress);

}  // namespace render
}  // namespace fdm

#endif  // FPGA_DEPTH_MAPPER_TOOLS_LIB_RENDERER_H_
