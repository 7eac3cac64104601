// Copyright (c) 2026, fpga_depth_mapper authors. BSD-3-Clause.
//
// CreateBackend (include/fpga_depth_mapper/backend_factory.h).
#include "fpga_depth_mapper/backend_factory.h"

#include <algorithm>
#include <memory>
#include <sstream>
#include <stdexcept>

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
  return f;
}

std::shared_ptr<MapUpdateBackend> OpenFpga(const BackendOptions& o) {
  std::shared_ptr<UioDevice> uio = UioDevice::Open(o.uio_name, UioPaths(), regs::kWindowBytes);
  std::shared_ptr<DmaBuffer> dma = DmaBuffer::Open(o.udmabuf_name);
  return std::make_shared<FpgaBackend>(uio, dma, FpgaOptionsFrom(o, "fpga"));
}

}  // namespace

std::shared_ptr<MapUpdateBackend> CreateBackend(const BackendOptions& options, std::string* note) {
  const std::string& b = options.backend;
  if (b == "emulation") {
    if (note) *note = "emulation (" + ToString(options.mode) + ")";
    return std::make_shared<EmulationBackend>(options.mode, options.threads);
  }
  if (b == "device-model") {
    DeviceModelOptions m;
    if (options.mode != EmulationMode::kDataflow) {
      m.engine = std::make_shared<EmulationBackend>(options.mode, options.threads);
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
    return std::make_shared<FpgaBackend>(model, model->dma(), f);
  }
  if (b == "fpga") {
    // DriverError is a std::runtime_error naming the device file and the fix.
    auto backend = OpenFpga(options);
    if (note)
      *note = "fpga (UIO '" + options.uio_name + "', u-dma-buf '" + options.udmabuf_name + "')";
    return backend;
  }
  if (b == "auto") {
    try {
      auto backend = OpenFpga(options);
      if (note)
        *note = "fpga (UIO '" + options.uio_name + "', u-dma-buf '" + options.udmabuf_name + "')";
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
