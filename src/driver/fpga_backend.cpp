// Copyright (c) 2026, fpga_depth_mapper authors. BSD-3-Clause.
#include "src/driver/fpga_backend.h"

#include <chrono>
#include <cstring>
#include <sstream>
#include <vector>

#include "fpga_depth_mapper/cycle_simulation.h"
#include "hw/kernel/datapath.h"
#include "hw/kernel/kernel_config.h"
#include "src/driver/dma_buffer.h"
#include "src/driver/driver_error.h"
#include "src/driver/output_check.h"
#include "src/driver/register_map.h"

namespace fdm {
namespace {

using Clock = std::chrono::steady_clock;

double MsSince(Clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}

const char* KindText(int kind) {
  switch (kind) {
    case 1:
      return "timeout";
    case 2:
      return "bad status";
    case 3:
      return "output failed the sanity check";
    case 4:
      return "cross-check mismatch";
    case 5:
      return "driver error";
    default:
      return "ok";
  }
}

}  // namespace

FpgaBackend::FpgaBackend(std::shared_ptr<DeviceIo> io, std::shared_ptr<DmaMemory> dma,
                         const FpgaBackendOptions& options,
                         std::shared_ptr<MapUpdateBackend> fallback)
    : io_(std::move(io)),
      dma_(std::move(dma)),
      options_(options),
      fallback_(std::move(fallback)),
      control_(io_.get()) {
  if (!fallback_) {
    auto emulation =
        std::make_shared<EmulationBackend>(options_.fallback_mode, options_.fallback_threads);
    emulation->set_model_hardware(options_.model_hardware);
    emulation->set_defer_hardware_model(options_.defer_hardware_model);
    fallback_ = emulation;
  }
  if (dma_->phys_addr() % kDmaAlignment != 0) {
    std::ostringstream s;
    s << dma_->Describe() << ": physical address 0x" << std::hex << dma_->phys_addr()
      << " is not aligned to " << std::dec << kDmaAlignment << " bytes";
    throw DmaAlignmentError(s.str(), dma_->Describe());
  }
  if (io_->WindowSize() < regs::kWindowBytes) {
    std::ostringstream s;
    s << io_->Describe() << ": register window of " << io_->WindowSize() << " bytes, need "
      << regs::kWindowBytes;
    throw DriverError(s.str(), io_->Describe());
  }
  control_.set_wait_mode(options_.wait_mode);
  if (!control_.Reset()) {
    Disable("the accelerator on " + io_->Describe() + " is not idle after a reset (AP_CTRL=" +
            std::to_string(control_.ReadStatus().raw) + ")");
  } else {
    Identify();
  }
}

void FpgaBackend::Identify() {
  // The smallest update the core runs: an empty map on black images (no
  // point is created or scanned), with the asked datapath's bit.
  ParamBlock p = DefaultParamBlock();
  p.width = static_cast<uint32_t>(kMinWidth);
  p.height = static_cast<uint32_t>(kMinHeight);
  p.fx = p.fy = static_cast<float>(kMinWidth);
  p.cx = p.cy = 0.5f * static_cast<float>(kMinWidth - 1);
  if (options_.datapath == Datapath::kFixed) p.options |= kOptionFixedDatapath;
  const size_t pixels = static_cast<size_t>(kMinWidth) * static_cast<size_t>(kMinHeight);
  const std::vector<MapPoint> map_in(pixels, EmptyMapPoint());
  const std::vector<uint8_t> image(pixels, 0);
  std::vector<MapPoint> map_out(pixels);
  MapUpdateRequest request;
  request.params = &p;
  request.map_in = map_in.data();
  request.keyframe_image = image.data();
  request.frame_image = image.data();
  const std::string what = "the identification update at open on " + io_->Describe();
  try {
    CheckCapacity(kMinWidth, kMinHeight);
  } catch (const DmaBufferTooSmallError& e) {
    Disable(what + " cannot run: " + e.what());
    return;
  }
  const DmaLayout layout = ComputeDmaLayout(kMinWidth, kMinHeight);
  MapUpdateResult result;
  std::string detail;
  FailKind kind;
  try {
    kind = RunOnHardware(request, layout, map_out.data(), &result, &detail);
  } catch (const std::runtime_error& e) {
    kind = FailKind::kDriverError;
    detail = e.what();
  }
  slot_valid_[0] = slot_valid_[1] = false;  // the next update stages its own buffers
  input_slot_ = 0;
  if (kind != FailKind::kNone) {
    bool idle = false;
    try {
      idle = control_.Reset();
    } catch (const std::runtime_error& e) {
      detail += std::string("; reset failed: ") + e.what();
    }
    Disable(what + " failed (" + KindText(static_cast<int>(kind)) + ": " + detail + ")" +
            (idle ? "" : "; the core does not return to idle after a reset"));
    return;
  }
  core_ = DecodeCoreIdentification(result.stats);
  CoreExpectation expected;
  expected.datapath = options_.datapath;
  const std::string mismatch = CoreMismatch(core_, expected);
  if (!mismatch.empty()) {
    throw CoreMismatchError("the accelerator on " + io_->Describe() + " is not usable: " + mismatch,
                            io_->Describe());
  }
  identified_ = true;
}

FpgaBackend::~FpgaBackend() = default;

void FpgaBackend::CheckCapacity(int width, int height) const {
  const DmaLayout l = ComputeDmaLayout(width, height);
  if (l.total > dma_->size()) {
    std::ostringstream s;
    s << dma_->Describe() << " is too small for " << width << "x" << height << " images: it has "
      << dma_->size() << " bytes, the update needs " << l.total << " (2 maps of " << l.map[0].size
      << " + 2 images of " << l.keyframe_image.size
      << " + parameters and stats, 4 KiB aligned); enlarge the u-dma-buf 'size' in the device tree";
    throw DmaBufferTooSmallError(s.str(), dma_->Describe(), l.total, dma_->size());
  }
}

FpgaCounters FpgaBackend::counters() const {
  std::lock_guard<std::mutex> lock(counters_mu_);
  return counters_;
}

bool FpgaBackend::hardware_disabled() const {
  std::lock_guard<std::mutex> lock(counters_mu_);
  return counters_.hardware_disabled;
}

void FpgaBackend::Disable(const std::string& reason) {
  disabled_reason_ = reason;
  std::lock_guard<std::mutex> lock(counters_mu_);
  counters_.hardware_disabled = true;
}

FpgaBackend::FailKind FpgaBackend::RunOnHardware(const MapUpdateRequest& request,
                                                 const DmaLayout& l, MapPoint* map_out,
                                                 MapUpdateResult* result, std::string* detail) {
  uint8_t* base = dma_->data();
  const size_t pixels = static_cast<size_t>(l.width) * static_cast<size_t>(l.height);
  const size_t map_bytes = pixels * sizeof(MapPoint);
  const int in = input_slot_;
  const int out = 1 - in;

  // 1. Inputs, CPU -> device.
  std::memcpy(base + l.params.offset, request.params, sizeof(ParamBlock));
  dma_->SyncForDevice(l.params.offset, l.params.size, DmaDirection::kToDevice);
  std::memcpy(base + l.keyframe_image.offset, request.keyframe_image, pixels);
  dma_->SyncForDevice(l.keyframe_image.offset, l.keyframe_image.size, DmaDirection::kToDevice);
  std::memcpy(base + l.frame_image.offset, request.frame_image, pixels);
  dma_->SyncForDevice(l.frame_image.offset, l.frame_image.size, DmaDirection::kToDevice);
  if (slot_valid_[in] && std::memcmp(base + l.map[in].offset, request.map_in, map_bytes) == 0) {
    std::lock_guard<std::mutex> lock(counters_mu_);
    ++counters_.input_reuses;  // the device already holds this map (it wrote it)
  } else {
    std::memcpy(base + l.map[in].offset, request.map_in, map_bytes);
    dma_->SyncForDevice(l.map[in].offset, map_bytes, DmaDirection::kToDevice);
    slot_valid_[in] = true;
  }
  // Poisoned stats: a core that does not write them fails the check.
  std::memset(base + l.stats.offset, 0, l.stats.size);
  dma_->SyncForDevice(l.stats.offset, l.stats.size, DmaDirection::kToDevice);
  // The output map belongs to the device from here on.
  slot_valid_[out] = false;
  dma_->SyncForDevice(l.map[out].offset, map_bytes, DmaDirection::kFromDevice);

  // 2. Arguments, start, wait.
  const uint64_t phys = dma_->phys_addr();
  control_.SetPointer(regs::Arg::kMapIn, phys + l.map[in].offset);
  control_.SetPointer(regs::Arg::kMapOut, phys + l.map[out].offset);
  control_.SetPointer(regs::Arg::kKeyframeImage, phys + l.keyframe_image.offset);
  control_.SetPointer(regs::Arg::kFrameImage, phys + l.frame_image.offset);
  control_.SetPointer(regs::Arg::kParams, phys + l.params.offset);
  control_.SetPointer(regs::Arg::kStats, phys + l.stats.offset);
  control_.Start(options_.wait_mode);
  const WaitResult w = control_.WaitDone(options_.timeout_ms);
  if (w.outcome == WaitOutcome::kTimeout) {
    *detail = w.detail;
    return FailKind::kTimeout;
  }
  if (w.outcome == WaitOutcome::kBadStatus) {
    *detail = w.detail;
    return FailKind::kBadStatus;
  }
  control_.Acknowledge();

  // 3. Outputs, device -> CPU; check before anything is replaced.
  dma_->SyncForCpu(l.stats.offset, l.stats.size, DmaDirection::kFromDevice);
  dma_->SyncForCpu(l.map[out].offset, map_bytes, DmaDirection::kFromDevice);
  slot_valid_[out] = true;
  UpdateStats stats;
  std::memcpy(&stats, base + l.stats.offset, sizeof(stats));
  const MapPoint* hw_map = reinterpret_cast<const MapPoint*>(base + l.map[out].offset);
  std::string problem = CheckUpdateOutput(stats, hw_map, pixels);
  if (problem.empty() && identified_ &&
      (stats.core_id != core_.id_word || stats.core_max_size != core_.max_size_word)) {
    UpdateStats now{};
    now.core_id = stats.core_id;
    now.core_max_size = stats.core_max_size;
    problem = "the core's identification changed since open (a bitstream reloaded?): " +
              core_.Describe() + " then, " + DecodeCoreIdentification(now).Describe() + " now";
  }
  if (!problem.empty()) {
    slot_valid_[out] = false;
    *detail = problem;
    return FailKind::kSanity;
  }
  if (options_.cross_check && identified_) {
    {
      std::lock_guard<std::mutex> lock(counters_mu_);
      ++counters_.cross_checks;
    }
    std::vector<MapPoint> ref(pixels);
    const MapUpdateResult emu = fallback_->Update(request, ref.data());
    // The emulation computes both datapaths and says so in its
    // identification words; the counters must agree.
    UpdateStats emu_stats = emu.stats;
    emu_stats.core_id = stats.core_id;
    emu_stats.core_max_size = stats.core_max_size;
    if (std::memcmp(ref.data(), hw_map, map_bytes) != 0 ||
        std::memcmp(&emu_stats, &stats, sizeof(stats)) != 0) {
      size_t first = 0;
      while (first < pixels && std::memcmp(&ref[first], &hw_map[first], sizeof(MapPoint)) == 0) {
        ++first;
      }
      std::ostringstream s;
      s << "hardware result differs from the emulation";
      if (first < pixels) {
        s << " first at pixel " << first << " (x " << first % l.width << ", y " << first / l.width
          << ")";
      } else {
        s << " in the stats block";
      }
      *detail = s.str();
      std::memcpy(map_out, ref.data(), map_bytes);  // the emulation's result stands
      *result = emu;
      return FailKind::kMismatch;
    }
  }
  std::memcpy(map_out, hw_map, map_bytes);
  input_slot_ = out;  // the result is the likely next input
  result->stats = stats;
  return FailKind::kNone;
}

MapUpdateResult FpgaBackend::Update(const MapUpdateRequest& request, MapPoint* map_out) {
  ValidateRequest(request);
  if (map_out == nullptr) throw MapUpdateError("FpgaBackend::Update: map_out is null");
  const size_t pixels = size_t(request.params->width) * size_t(request.params->height);
  if (map_out < request.map_in + pixels && request.map_in < map_out + pixels) {
    throw MapUpdateError("FpgaBackend::Update: map_out aliases map_in");
  }
  std::lock_guard<std::mutex> lock(update_mu_);
  const Clock::time_point t0 = Clock::now();
  {
    std::lock_guard<std::mutex> c(counters_mu_);
    ++counters_.updates;
  }
  const int w = static_cast<int>(request.params->width);
  const int h = static_cast<int>(request.params->height);
  if (disabled_reason_.empty()) {
    try {
      CheckCapacity(w, h);
    } catch (const DmaBufferTooSmallError& e) {
      Disable(e.what());
    }
  }

  MapUpdateResult result;
  std::string note;
  FailKind kind = FailKind::kNone;
  const Datapath datapath = DatapathOf(*request.params);
  if (disabled_reason_.empty() && !core_.Computes(datapath)) {
    {
      std::lock_guard<std::mutex> c(counters_mu_);
      ++counters_.unsupported_datapath;
    }
    note = std::string("the core computes the ") + DatapathsText(core_.datapaths) +
           " datapath only, this update asks for " + DatapathName(datapath) +
           ": run on the emulation (" + core_.Describe() + ")";
  } else if (disabled_reason_.empty()) {
    if (layout_.width != w || layout_.height != h) {
      layout_ = ComputeDmaLayout(w, h);
      slot_valid_[0] = slot_valid_[1] = false;
    }
    std::string detail;
    try {
      kind = RunOnHardware(request, layout_, map_out, &result, &detail);
    } catch (const std::runtime_error& e) {  // DriverError and friends
      kind = FailKind::kDriverError;
      detail = e.what();
    }
    if (kind == FailKind::kNone) {
      result.backend = options_.name;
      result.fell_back = false;
      // The cycle simulation over the workload the output map shows (the
      // fabric returns no per-point steps: scanned flags and the total steps,
      // scan_workload.h).
      if (options_.model_hardware && options_.defer_hardware_model) {
        result.workload = std::make_shared<const ScanWorkload>(ApproximateWorkloadFromMap(
            static_cast<int>(request.params->width), static_cast<int>(request.params->height),
            map_out, result.stats));
      } else if (options_.model_hardware) {
        result.modelled_hw_ms = ModelledHardwareMsFromMap(*request.params, map_out, result.stats);
      }
      result.wall_ms = MsSince(t0);
      std::lock_guard<std::mutex> c(counters_mu_);
      ++counters_.hardware_ok;
      counters_.consecutive_failures = 0;
      counters_.control = control_.counters();
      return result;
    }
    // Failure: reset, count, maybe give up on the hardware.
    slot_valid_[0] = slot_valid_[1] = false;
    bool idle = false;
    try {
      idle = control_.Reset();
    } catch (const std::runtime_error& e) {
      detail += std::string("; reset failed: ") + e.what();
    }
    note = std::string(KindText(static_cast<int>(kind))) + ": " + detail;
    uint64_t consecutive;
    {
      std::lock_guard<std::mutex> c(counters_mu_);
      switch (kind) {
        case FailKind::kTimeout:
          ++counters_.timeouts;
          break;
        case FailKind::kBadStatus:
          ++counters_.bad_status;
          break;
        case FailKind::kSanity:
          ++counters_.sanity_failures;
          break;
        case FailKind::kMismatch:
          ++counters_.cross_check_mismatches;
          break;
        default:
          ++counters_.driver_errors;
          break;
      }
      consecutive = ++counters_.consecutive_failures;
      counters_.last_failure = note;
    }
    if (!idle) {
      Disable("the accelerator on " + io_->Describe() +
              " does not return to idle after a reset (a PL reset line, UIO '<name>_reset', "
              "is needed); last failure: " +
              note);
    } else if (options_.max_failures > 0 && consecutive >= uint64_t(options_.max_failures)) {
      Disable("the accelerator failed " + std::to_string(consecutive) +
              " updates in a row; last failure: " + note);
    }
    note += "; update redone on the emulation";
    if (!disabled_reason_.empty()) {
      note += "; hardware now disabled, staying on the emulation (" + disabled_reason_ + ")";
    }
  } else if (note.empty()) {
    note = "hardware disabled, running on the emulation: " + disabled_reason_;
  }

  if (kind != FailKind::kMismatch) result = fallback_->Update(request, map_out);
  result.fell_back = true;
  result.note = note;
  result.wall_ms = MsSince(t0);
  std::lock_guard<std::mutex> c(counters_mu_);
  ++counters_.fallbacks;
  counters_.control = control_.counters();
  return result;
}

}  // namespace fdm
