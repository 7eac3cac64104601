// Copyright (c) 2026, fpga_depth_mapper authors. BSD-3-Clause.
#include "fpga_depth_mapper/map_update_backend.h"

#include <cmath>
#include <sstream>

#include "hw/kernel/kernel_config.h"
#include "hw/kernel/kernel_types.h"
#include "hw/kernel/scan_point_generator.h"

namespace fdm {

// Every scan position of an image of this size fits the signed Q11.20 words.
static_assert(kMaxSoftwareWidth <= (1 << (31 - kScanFracBits)) &&
                  kMaxSoftwareHeight <= (1 << (31 - kScanFracBits)),
              "the software size limit exceeds the kernel's fixed-point scan positions");

namespace {

[[noreturn]] void Fail(int line, const std::string& what) {
  std::ostringstream s;
  s << __FILE__ << ":" << line << ": invalid map update request: " << what;
  throw MapUpdateError(s.str());
}

template <typename T>
std::string Str(T v) {
  std::ostringstream s;
  s << v;
  return s.str();
}

}  // namespace

std::string ImageSizeProblem(int width, int height, ImageSizeLimit limit) {
  if (width < kMinWidth || height < kMinHeight) {
    return "image " + Str(width) + "x" + Str(height) + " is smaller than the minimum " +
           Str(kMinWidth) + "x" + Str(kMinHeight);
  }
  if (limit == ImageSizeLimit::kSoftware) {
    if (width <= kMaxSoftwareWidth && height <= kMaxSoftwareHeight) return "";
    return "image " + Str(width) + "x" + Str(height) + " exceeds the emulation's maximum " +
           Str(kMaxSoftwareWidth) + "x" + Str(kMaxSoftwareHeight) +
           ": downscale the input (offline_mapper --downscale N, the node's ~downscale)";
  }
  if (width <= kMaxWidth && height <= kMaxHeight) return "";
  const int factor_w = (width + kMaxWidth - 1) / kMaxWidth;
  const int factor_h = (height + kMaxHeight - 1) / kMaxHeight;
  const int factor = factor_w > factor_h ? factor_w : factor_h;
  return "image " + Str(width) + "x" + Str(height) + " exceeds the accelerator's design point " +
         Str(kMaxWidth) + "x" + Str(kMaxHeight) +
         " (hw/kernel/kernel_config.h: frame cache and row buffers), which binds the fpga and "
         "device-model backends and the dataflow and concurrent emulation; downscale the input "
         "by " + Str(factor) + " (offline_mapper --downscale " + Str(factor) +
         ", the node's ~downscale:=" + Str(factor) +
         ") or use the parallel emulation (--backend emulation --mode parallel), which takes "
         "any size";
}

void ValidateRequest(const MapUpdateRequest& request, ImageSizeLimit limit) {
  if (request.params == nullptr) Fail(__LINE__, "params is null");
  if (request.map_in == nullptr) Fail(__LINE__, "map_in is null");
  if (request.keyframe_image == nullptr) Fail(__LINE__, "keyframe_image is null");
  if (request.frame_image == nullptr) Fail(__LINE__, "frame_image is null");
  const ParamBlock& p = *request.params;
  if (p.magic != kParamBlockMagic) {
    std::ostringstream s;
    s << "params.magic = 0x" << std::hex << p.magic << ", expected 0x" << kParamBlockMagic;
    Fail(__LINE__, s.str());
  }
  if (p.version != kParamBlockVersion) {
    Fail(__LINE__, "params.version = " + Str(p.version) + ", expected " + Str(kParamBlockVersion));
  }
  const bool design_point = limit == ImageSizeLimit::kDesignPoint;
  const uint32_t max_width = static_cast<uint32_t>(design_point ? kMaxWidth : kMaxSoftwareWidth);
  const uint32_t max_height =
      static_cast<uint32_t>(design_point ? kMaxHeight : kMaxSoftwareHeight);
  const char* which = design_point ? " (the accelerator's design point)" : "";
  if (p.width < static_cast<uint32_t>(kMinWidth) || p.width > max_width) {
    Fail(__LINE__, "params.width = " + Str(p.width) + " outside [" + Str(kMinWidth) + ", " +
                       Str(max_width) + "]" + which);
  }
  if (p.height < static_cast<uint32_t>(kMinHeight) || p.height > max_height) {
    Fail(__LINE__, "params.height = " + Str(p.height) + " outside [" + Str(kMinHeight) + ", " +
                       Str(max_height) + "]" + which);
  }
  const char* intrinsic_names[4] = {"fx", "fy", "cx", "cy"};
  const float intrinsics[4] = {p.fx, p.fy, p.cx, p.cy};
  for (int i = 0; i < 4; ++i) {
    if (!std::isfinite(intrinsics[i])) {
      Fail(__LINE__, std::string("params.") + intrinsic_names[i] + " = " + Str(intrinsics[i]) +
                         " is not finite");
    }
  }
  if (!(p.fx > 0.0f) || !(p.fy > 0.0f)) {
    Fail(__LINE__, "focal length must be positive: fx = " + Str(p.fx) + ", fy = " + Str(p.fy));
  }
  for (int i = 0; i < 9; ++i) {
    if (!std::isfinite(p.r[i])) {
      Fail(__LINE__, "params.r[" + Str(i) + "] = " + Str(p.r[i]) + ": pose is not finite");
    }
  }
  for (int i = 0; i < 3; ++i) {
    if (!std::isfinite(p.t[i])) {
      Fail(__LINE__, "params.t[" + Str(i) + "] = " + Str(p.t[i]) + ": pose is not finite");
    }
  }
  // Limits of the accelerator's fixed-size buffers and loops.
  if (!(p.gradient_sample_dist > 0.0f && p.gradient_sample_dist <= kMaxGradientSampleDist)) {
    Fail(__LINE__, "params.gradient_sample_dist = " + Str(p.gradient_sample_dist) +
                       " outside (0, " + Str(kMaxGradientSampleDist) +
                       "] (the keyframe patch is +-" + Str(kPatchRadius) + " pixels)");
  }
  if (!(p.min_depth > 0.0f) || !std::isfinite(p.min_depth)) {
    Fail(__LINE__, "params.min_depth = " + Str(p.min_depth) + " must be positive and finite");
  }
  if (!(p.max_epl_length_crop > 0.0f) || !(p.min_epl_length_crop >= 0.0f) ||
      !(MaxScanStepsFor(p) <= static_cast<float>(kMaxScanSteps))) {
    Fail(__LINE__, "scan of up to " + Str(MaxScanStepsFor(p)) + " steps (max_epl_length_crop " +
                       Str(p.max_epl_length_crop) + ", min_epl_length_crop " +
                       Str(p.min_epl_length_crop) + ", gradient_sample_dist " +
                       Str(p.gradient_sample_dist) + ") exceeds the kernel's " +
                       Str(kMaxScanSteps));
  }
  if (!(p.sample_point_to_border >= 2.0f * p.gradient_sample_dist + 1.0f)) {
    Fail(__LINE__, "params.sample_point_to_border = " + Str(p.sample_point_to_border) +
                       " must be >= 2*gradient_sample_dist + 1 (samples inside the frame)");
  }
}

}  // namespace fdm
