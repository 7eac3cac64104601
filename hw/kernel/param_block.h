// Copyright (c) 2026, fpga_depth_mapper authors. BSD-3-Clause.
//
// The parameter block of one map update (DESIGN.md section 4): image size,
// intrinsics, the relative pose and every algorithm threshold. The host
// writes it into a DMA buffer; the accelerator reads it over m_axi at the
// start of an update. All fields are 4 bytes (float32 or uint32/int32),
// little-endian, no padding; the layout is fixed by the static_asserts below.
//
// Defaults are LSD-SLAM's (lsd_slam_core/src/util/settings.h) at full
// resolution with depthSmoothingFactor = 1.
//
// Standard headers only: this file is part of the synthesizable kernel.
#ifndef FPGA_DEPTH_MAPPER_HW_KERNEL_PARAM_BLOCK_H_
#define FPGA_DEPTH_MAPPER_HW_KERNEL_PARAM_BLOCK_H_

#include <cstddef>
#include <cstdint>

namespace fdm {

constexpr uint32_t kParamBlockMagic = 0x4644504Du;  // "FDPM"
constexpr uint32_t kParamBlockVersion = 1u;

/// ParamBlock::options bits.
constexpr uint32_t kOptionSubpixelStereo = 1u << 0;       ///< LSD-SLAM useSubpixelStereo
constexpr uint32_t kOptionAllowNegativeIdepths = 1u << 1;  ///< LSD-SLAM allowNegativeIdepths
/// The `fixed` datapath (fixed_scan.h) instead of `float`. The emulation
/// has both and follows the bit; a synthesized core has the one it was built
/// with (FDM_DATAPATH_FIXED, datapath.h), and the host checks the bit against it.
constexpr uint32_t kOptionFixedDatapath = 1u << 2;

struct ParamBlock {
  uint32_t magic;    ///< kParamBlockMagic
  uint32_t version;  ///< kParamBlockVersion
  uint32_t width;    ///< image width in pixels (<= kMaxWidth)
  uint32_t height;   ///< image height in pixels (<= kMaxHeight)

  // Pinhole intrinsics of keyframe and new frame (same camera), pixels.
  float fx, fy, cx, cy;

  // Relative pose: keyframe camera coordinates to new-frame camera
  // coordinates, X_frame = R * X_keyframe + t (LSD-SLAM's otherToThis with
  // "other" = keyframe, "this" = reference frame). Row-major R.
  float r[9];
  float t[3];

  uint32_t options;  ///< kOption* bits

  // Gradient / epipolar-line checks.
  float min_abs_grad_create;     ///< MIN_ABS_GRAD_CREATE
  float min_abs_grad_decrease;   ///< MIN_ABS_GRAD_DECREASE
  float min_epl_length_squared;  ///< MIN_EPL_LENGTH_SQUARED
  float min_epl_grad_squared;    ///< MIN_EPL_GRAD_SQUARED
  float min_epl_angle_squared;   ///< MIN_EPL_ANGLE_SQUARED
  float gradient_sample_dist;    ///< GRADIENT_SAMPLE_DIST
  float min_depth;               ///< MIN_DEPTH (m); full search range is [0, 1/min_depth]

  // Line stereo.
  float stereo_epl_var_fac;         ///< STEREO_EPL_VAR_FAC (search prior +- fac*sigma)
  float max_epl_length_crop;        ///< MAX_EPL_LENGTH_CROP
  float min_epl_length_crop;        ///< MIN_EPL_LENGTH_CROP
  float sample_point_to_border;     ///< SAMPLE_POINT_TO_BORDER
  float max_error_stereo;           ///< MAX_ERROR_STEREO
  float min_distance_error_stereo;  ///< MIN_DISTANCE_ERROR_STEREO
  float camera_pixel_noise2;        ///< cameraPixelNoise2
  float tracking_residual;          ///< Frame::initialTrackedResidual (no tracker: configurable)
  float division_eps;               ///< DIVISION_EPS

  // Hypothesis handling.
  float max_var;                           ///< MAX_VAR
  float var_random_init_initial;           ///< VAR_RANDOM_INIT_INITIAL (fill-holes variance)
  float succ_var_inc_fac;                  ///< SUCC_VAR_INC_FAC
  float fail_var_inc_fac;                  ///< FAIL_VAR_INC_FAC
  float diff_fac_observe;                  ///< DIFF_FAC_OBSERVE
  float validity_counter_inc;              ///< VALIDITY_COUNTER_INC
  float validity_counter_dec;              ///< VALIDITY_COUNTER_DEC
  float validity_counter_max;              ///< VALIDITY_COUNTER_MAX
  float validity_counter_max_variable;     ///< VALIDITY_COUNTER_MAX_VARIABLE
  float validity_counter_initial_observe;  ///< VALIDITY_COUNTER_INITIAL_OBSERVE
  int32_t min_blacklist;                   ///< MIN_BLACKLIST

  // Skip logic (LSD-SLAM's nextStereoFrameMinID increment).
  float num_frames_tracked_on_keyframe;  ///< Frame::numFramesTrackedOnThis
  float num_mapped_on_keyframe;          ///< Frame::numMappedOnThis

  // Filters.
  int32_t val_sum_min_for_create;       ///< VAL_SUM_MIN_FOR_CREATE
  int32_t val_sum_min_for_unblacklist;  ///< VAL_SUM_MIN_FOR_UNBLACKLIST
  float val_sum_min_for_keep;           ///< VAL_SUM_MIN_FOR_KEEP
  float diff_fac_smoothing;             ///< DIFF_FAC_SMOOTHING
  float reg_dist_var;                   ///< REG_DIST_VAR

  uint32_t reserved[9];  ///< zero (pads the block to 256 bytes)
};

static_assert(sizeof(ParamBlock) == 256, "ParamBlock: 64 words, no padding");
static_assert(offsetof(ParamBlock, fx) == 16, "ParamBlock layout");
static_assert(offsetof(ParamBlock, r) == 32, "ParamBlock layout");
static_assert(offsetof(ParamBlock, options) == 80, "ParamBlock layout");

/// LSD-SLAM's defaults; image size, intrinsics and pose left zero.
inline ParamBlock DefaultParamBlock() {
  ParamBlock p{};
  p.magic = kParamBlockMagic;
  p.version = kParamBlockVersion;
  p.r[0] = p.r[4] = p.r[8] = 1.0f;
  p.options = kOptionSubpixelStereo | kOptionAllowNegativeIdepths;
  p.min_abs_grad_create = 5.0f;
  p.min_abs_grad_decrease = 5.0f;
  p.min_epl_length_squared = 1.0f * 1.0f;
  p.min_epl_grad_squared = 2.0f * 2.0f;
  p.min_epl_angle_squared = 0.3f * 0.3f;
  p.gradient_sample_dist = 1.0f;
  p.min_depth = 0.05f;
  p.stereo_epl_var_fac = 2.0f;
  p.max_epl_length_crop = 30.0f;
  p.min_epl_length_crop = 3.0f;
  p.sample_point_to_border = 7.0f;
  p.max_error_stereo = 1300.0f;
  p.min_distance_error_stereo = 1.5f;
  p.camera_pixel_noise2 = 4.0f * 4.0f;
  p.tracking_residual = 1.0f;
  p.division_eps = 1e-10f;
  p.max_var = 0.5f * 0.5f;
  p.var_random_init_initial = 0.5f * (0.5f * 0.5f);
  p.succ_var_inc_fac = 1.01f;
  p.fail_var_inc_fac = 1.1f;
  p.diff_fac_observe = 1.0f * 1.0f;
  p.validity_counter_inc = 5.0f;
  p.validity_counter_dec = 5.0f;
  p.validity_counter_max = 5.0f;
  p.validity_counter_max_variable = 250.0f;
  p.validity_counter_initial_observe = 5.0f;
  p.min_blacklist = -1;
  p.num_frames_tracked_on_keyframe = 0.0f;
  p.num_mapped_on_keyframe = 0.0f;
  p.val_sum_min_for_create = 30;
  p.val_sum_min_for_unblacklist = 100;
  p.val_sum_min_for_keep = 24.0f;
  p.diff_fac_smoothing = 1.0f * 1.0f;
  p.reg_dist_var = 0.075f * 0.075f;
  return p;
}

}  // namespace fdm

#endif  // FPGA_DEPTH_MAPPER_HW_KERNEL_PARAM_BLOCK_H_
