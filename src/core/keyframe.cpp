// Copyright (c) 2026, fpga_depth_mapper authors. BSD-3-Clause.
#include "fpga_depth_mapper/keyframe.h"

#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>

namespace fdm {

namespace {

void CheckMapSize(const Keyframe& kf) {
  const size_t expected = static_cast<size_t>(kf.width()) * static_cast<size_t>(kf.height());
  if (kf.map.size() != expected) {
    std::ostringstream s;
    s << __FILE__ << ":" << __LINE__ << ": keyframe " << kf.id << " has " << kf.map.size()
      << " map points for a " << kf.width() << "x" << kf.height() << " image";
    throw std::logic_error(s.str());
  }
}

// A CV_32FC1 image with f(point) at published points and NaN elsewhere.
template <typename F>
cv::Mat PublishedImage(const Keyframe& kf, F f) {
  CheckMapSize(kf);
  cv::Mat out(kf.height(), kf.width(), CV_32FC1,
              cv::Scalar(std::numeric_limits<float>::quiet_NaN()));
  for (int y = 0; y < kf.height(); ++y) {
    float* row = out.ptr<float>(y);
    const MapPoint* points = kf.map.data() + static_cast<size_t>(y) * kf.width();
    for (int x = 0; x < kf.width(); ++x) {
      if (IsPublishedPoint(points[x])) row[x] = f(points[x]);
    }
  }
  return out;
}

}  // namespace

int Keyframe::CountValid() const {
  CheckMapSize(*this);
  int n = 0;
  for (const MapPoint& p : map) n += IsPublishedPoint(p) ? 1 : 0;
  return n;
}

cv::Mat Keyframe::DepthMeters() const {
  return PublishedImage(*this, [](const MapPoint& p) { return 1.0f / p.idepth_smoothed; });
}

cv::Mat Keyframe::InverseDepth() const {
  return PublishedImage(*this, [](const MapPoint& p) { return p.idepth_smoothed; });
}

cv::Mat Keyframe::InverseDepthVariance() const {
  return PublishedImage(*this, [](const MapPoint& p) { return p.idepth_var_smoothed; });
}

KeyframeImages Keyframe::PublishedImages() const {
  KeyframeImages out;
  PublishedImages(&out);
  return out;
}

void Keyframe::PublishedImages(KeyframeImages* out) const {
  CheckMapSize(*this);
  if (!out) throw std::invalid_argument("Keyframe::PublishedImages: null output");
  const float nan = std::numeric_limits<float>::quiet_NaN();
  // A buffer shared with someone else is replaced, never written.
  for (cv::Mat* m : {&out->depth, &out->idepth, &out->variance}) {
    if (m->u && m->u->refcount > 1) m->release();
    m->create(height(), width(), CV_32FC1);
  }
  int valid = 0;
  for (int y = 0; y < height(); ++y) {
    float* depth = out->depth.ptr<float>(y);
    float* idepth = out->idepth.ptr<float>(y);
    float* variance = out->variance.ptr<float>(y);
    const MapPoint* points = map.data() + static_cast<size_t>(y) * width();
    for (int x = 0; x < width(); ++x) {
      const MapPoint& p = points[x];
      if (!IsPublishedPoint(p)) {
        depth[x] = nan;
        idepth[x] = nan;
        variance[x] = nan;
        continue;
      }
      depth[x] = 1.0f / p.idepth_smoothed;
      idepth[x] = p.idepth_smoothed;
      variance[x] = p.idepth_var_smoothed;
      ++valid;
    }
  }
  out->valid = valid;
}

double Keyframe::ComputeMeanIdepth(int* published) const {
  CheckMapSize(*this);
  double sum = 0;
  int64_t n = 0;
  for (const MapPoint& p : map) {
    if (IsPublishedPoint(p)) {
      sum += p.idepth_smoothed;
      ++n;
    }
  }
  if (published != nullptr) *published = static_cast<int>(n);
  return n > 0 ? sum / static_cast<double>(n) : 0.0;
}

Keyframe TransformKeyframe(const Keyframe& keyframe, const Sim3& world_from_map) {
  Keyframe k = keyframe;
  k.camera_to_world = world_from_map.Apply(keyframe.camera_to_world);
  ScaleMapDepth(static_cast<float>(world_from_map.scale), &k.map);
  k.mean_idepth = keyframe.mean_idepth / world_from_map.scale;
  return k;
}

void ScaleMapDepth(float scale, std::vector<MapPoint>* map) {
  const float s = scale, s2 = s * s;
  for (MapPoint& p : *map) {
    p.idepth /= s;
    p.idepth_var /= s2;
    if (p.idepth_smoothed != -1.0f) p.idepth_smoothed /= s;
    if (p.idepth_var_smoothed > 0) p.idepth_var_smoothed /= s2;
  }
}

}  // namespace fdm
