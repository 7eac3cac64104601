// Copyright (c) 2026, fpga_depth_mapper authors. BSD-3-Clause.
//
// libFuzzer target: the EuRoC readers (sensor.yaml, data.csv of a camera,
// the ground-truth state csv). The first byte picks the reader. A reader may
// only accept or throw DatasetError; anything else is a finding.
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <string>

#include "fpga_depth_mapper/dataset.h"
#include "fuzz/fuzz_util.h"
#include "lib/euroc.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size < 1) return 0;
  const fdm::fuzz::InputFile file = fdm::fuzz::WriteInput(data + 1, size - 1, "euroc");
  try {
    switch (data[0] % 3) {
      case 0: {
        const fdm::euroc::CameraSensor s = fdm::euroc::ReadCameraSensor(file);
        (void)s;
        break;
      }
      case 1:
        for (const fdm::euroc::ImageEntry& e : fdm::euroc::ReadImageList(file)) {
          if (e.filename.empty()) std::abort();
        }
        break;
      default:
        fdm::euroc::ReadGroundTruth(file);
        break;
    }
  } catch (const fdm::DatasetError&) {
  }
  return 0;
}
