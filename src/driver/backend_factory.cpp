// Copyright (c) 2026, fpga_depth_mapper authors. BSD-3-Clause.
//
// CreateBackend (include/fpga_depth_mapper/backend_factory.h).
#include "fpga_depth_mapper/backend_factory.h"

#include <algorithm>
#include <memory>
#include <sstream>
#include <stdexcept>
#include <utility>

#include "src/driver/device_model.h"
#include "src/driver/dma_buffer.h"
#include "src/driver/driver_error.h"
#include "src/driver/fpga_backend.h"
#include "src/driver/register_map.h"
#include "src/driver/uio_device.h"

namespace fdm {
namespace {

constexpr double kDeviceModelMinTimeoutMs = 60000.0;

FpgaBackendOptions FpgaOptionsFrom(const BackendOptions& o, const std::string& name) {
  FpgaBackendOptions f;
  f.name = name;
  f.timeout_ms = o.timeout_ms;
  f.max_failures = o.max_failures;
  f.cross_check = o.cross_check;
  f.fallback_mode = o.mode;
  f.fallback_threads = o.threads;
  f.model_hardware = o.model_hardware;
  f.defer_hardware_model = o.defer_hardware_model;
  f.datapath = o.datapath;
  return f;
}

std::string CoreNote(const FpgaBackend& b) {
  return ", core: " + (b.hardware_disabled() ? std::string("not identified (hardware disabled)")
                                             : b.core().Describe());
}

// The device-model backend with a fault injected into every k-th update.
class PeriodicFaultBackend : public MapUpdateBackend {
 public:
  PeriodicFaultBackend(std::shared_ptr<MapUpdateBackend> inner, std::shared_ptr<DeviceModel> model,
                       ModelFault fault, int every)
      : inner_(std::move(inner)), model_(std::move(model)), fault_(fault), every_(every) {}
  std::string Name() const override { return inner_->Name(); }
  MapUpdateResult Update(const MapUpdateRequest& request, MapPoint* map_out) override {
    if (++updates_ % static_cast<uint64_t>(every_) == 0) model_->InjectFault(fault_, 1);
    return inner_->Update(request, map_out);
  }

 private:
  std::shared_ptr<MapUpdateBackend> inner_;
  std::shared_ptr<DeviceModel> model_;
  ModelFault fault_;
  int every_;
  uint64_t updates_ = 0;
};

std::shared_ptr<FpgaBackend> OpenFpga(const BackendOptions& o) {
  std::shared_ptr<UioDevice> uio = UioDevice::Open(o.uio_name, UioPaths(), regs::kWindowBytes);
  std::shared_ptr<DmaBuffer> dma = DmaBuffer::Open(o.udmabuf_name);
  return std::make_shared<FpgaBackend>(uio, dma, FpgaOptionsFrom(o, "fpga"));
}

}  // namespace

std::shared_ptr<MapUpdateBackend> CreateBackend(const BackendOptions& options, std::string* note) {
  const std::string& b = options.backend;
  if (b == "emulation") {
    if (note) *note = "emulation (" + ToString(options.mode) + ")";
    auto emulation = std::make_shared<EmulationBackend>(options.mode, options.threads);
    emulation->set_model_hardware(options.model_hardware);
    emulation->set_defer_hardware_model(options.defer_hardware_model);
    return emulation;
  }
  if (b == "device-model") {
    DeviceModelOptions m;
    m.built_datapath = options.model_datapath;
    m.built_max_width = options.model_max_width;
    m.built_max_height = options.model_max_height;
    if (options.mode != EmulationMode::kDataflow) {
      auto engine = std::make_shared<EmulationBackend>(options.mode, options.threads);
      // The FPGA backend models the update from the output map, as on a board.
      engine->set_model_hardware(false);
      m.engine = engine;
    }
    auto model = std::make_shared<DeviceModel>(m);
    // The model computes in software at emulation speed (seconds per VGA
    // update on a slow or busy CPU, where the fabric takes ~16 ms), so the
    // board's timeout would turn load into fallbacks: wait at least
    // kDeviceModelMinTimeoutMs. Timeouts themselves are tested on the model
    // with FpgaBackend directly.
    FpgaBackendOptions f = FpgaOptionsFrom(options, "device-model");
    f.timeout_ms = std::max(f.timeout_ms, kDeviceModelMinTimeoutMs);
    if (note) {
      *note = std::string("device model (software stand-in for the accelerator, running ") +
              (m.engine ? "the " + ToString(options.mode) + " emulation" : std::string("map_update_top")) +
              ", timeout " +
              std::to_string(static_cast<int>(f.timeout_ms)) + " ms)";
    }
    auto backend = std::make_shared<FpgaBackend>(model, model->dma(), f);
    if (note) *note += CoreNote(*backend);
    if (options.model_fault_every > 0) {
      const ModelFault fault = ParseModelFault(options.model_fault);
      if (note) {
        *note += ", fault '" + options.model_fault + "' every " +
                 std::to_string(options.model_fault_every) + " updates";
      }
      return std::make_shared<PeriodicFaultBackend>(backend, model, fault,
                                                    options.model_fault_every);
    }
    return backend;
  }
  if (b == "fpga") {
    // DriverError is a std::runtime_error naming the device file and the fix.
    auto backend = OpenFpga(options);
    if (note) {
      *note = "fpga (UIO '" + options.uio_name + "', u-dma-buf '" + options.udmabuf_name + "')" +
              CoreNote(*backend);
    }
    return backend;
  }
  if (b == "auto") {
    try {
      auto backend = OpenFpga(options);
      if (note) {
        *note = "fpga (UIO '" + options.uio_name + "', u-dma-buf '" + options.udmabuf_name +
                "')" + CoreNote(*backend);
      }
      return backend;
    } catch (const DriverError& e) {
      if (note)
        *note = std::string("FPGA not used (") + e.what() + "); running on the emulation (" +
                ToString(options.mode) + ")";
      return std::make_shared<EmulationBackend>(options.mode, options.threads);
    }
  }
  throw std::invalid_argument("unknown backend '" + b +
                              "' (expected auto, fpga, emulation or device-model)");
}

}  // namespace fdm
