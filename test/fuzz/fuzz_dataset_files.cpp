// Copyright (c) 2026, fpga_depth_mapper authors. BSD-3-Clause.
//
// libFuzzer target: the TUM dataset readers (rgb.txt / depth.txt,
// groundtruth.txt, camera.txt). The first byte picks the reader, the rest is
// the file. A reader may only accept or throw DatasetError (line-numbered);
// anything else (another exception, a crash, UB) is a finding.
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <string>

#include "fpga_depth_mapper/dataset.h"
#include "fuzz/fuzz_util.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size < 1) return 0;
  const fdm::fuzz::InputFile file = fdm::fuzz::WriteInput(data + 1, size - 1, "dataset");
  try {
    switch (data[0] % 3) {
      case 0:
        for (const fdm::TimedPath& p : fdm::ReadTimedPathList(file)) {
          if (!std::isfinite(p.timestamp) || p.path.empty()) std::abort();
        }
        break;
      case 1:
        for (const fdm::TimedPose& p : fdm::ReadTrajectory(file)) {
          if (!std::isfinite(p.timestamp) || !p.camera_to_world.matrix().allFinite()) std::abort();
        }
        break;
      default: {
        const fdm::PinholeCamera c = fdm::ReadCameraFile(file);
        c.Validate();  // what the reader returns is a valid camera
        break;
      }
    }
  } catch (const fdm::DatasetError&) {
  }
  return 0;
}
