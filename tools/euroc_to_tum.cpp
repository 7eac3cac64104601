// Copyright (c) 2026, fpga_depth_mapper authors. BSD-3-Clause.
//
// euroc_to_tum: converts cam0 of a EuRoC MAV folder to the TUM layout
// (DESIGN.md section 8), composing the body ground truth with the cam0
// extrinsic (see tools/lib/euroc.h).
//
//   euroc_to_tum --euroc DIR --out DIR [--max-frames N] [--start S]
//
// Exit status: 0 on success, 1 on unusable input, 2 for bad arguments.
#include <chrono>
#include <cstdio>
#include <iostream>
#include <string>

#include "lib/euroc.h"

namespace {

void Usage(std::ostream& out) {
  out << "usage: euroc_to_tum --euroc DIR --out DIR [--max-frames N] [--start S]\n"
         "  --euroc DIR       EuRoC sequence: the folder containing mav0/, or mav0 itself\n"
         "  --out DIR         output TUM-layout folder (rgb/, rgb.txt, groundtruth.txt,\n"
         "                    camera.txt with the distorted cam0 model)\n"
         "  --max-frames N    convert at most N images (default: all)\n"
         "  --start S         skip the first S images of cam0/data.csv (default 0)\n";
}

bool ParseCount(const std::string& flag, const std::string& text, size_t* value) {
  try {
    size_t used = 0;
    const unsigned long long v = std::stoull(text, &used);
    if (used != text.size() || text[0] == '-') throw std::invalid_argument(text);
    *value = static_cast<size_t>(v);
    return true;
  } catch (const std::exception&) {
    std::cerr << "euroc_to_tum: " << flag << " needs a non-negative integer, got '" << text
              << "'\n";
    return false;
  }
}

}  // namespace

int main(int argc, char** argv) {
  std::string euroc_dir, out_dir;
  fdm::euroc::ConvertOptions options;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    std::string v;
    auto value = [&](std::string* out) {
      if (i + 1 >= argc) {
        std::cerr << "euroc_to_tum: " << a << " needs a value\n";
        return false;
      }
      *out = argv[++i];
      return true;
    };
    if (a == "--help" || a == "-h") {
      Usage(std::cout);
      return 0;
    } else if (a == "--euroc") {
      if (!value(&euroc_dir)) return 2;
    } else if (a == "--out") {
      if (!value(&out_dir)) return 2;
    } else if (a == "--max-frames") {
      if (!value(&v) || !ParseCount(a, v, &options.max_frames)) return 2;
    } else if (a == "--start") {
      if (!value(&v) || !ParseCount(a, v, &options.start)) return 2;
    } else {
      std::cerr << "euroc_to_tum: unknown argument '" << a << "'\n";
      Usage(std::cerr);
      return 2;
    }
  }
  if (euroc_dir.empty() || out_dir.empty()) {
    std::cerr << "euroc_to_tum: --euroc and --out are required\n";
    Usage(std::cerr);
    return 2;
  }

  const auto t0 = std::chrono::steady_clock::now();
  options.progress = [](size_t done, size_t total) {
    if (done % 10 == 0 || done == total) {
      std::fprintf(stderr, "\reuroc_to_tum: %zu / %zu frames (%3.0f%%)", done, total,
                   100.0 * static_cast<double>(done) / static_cast<double>(total));
      if (done == total) std::fprintf(stderr, "\n");
    }
  };
  try {
    const fdm::euroc::ConvertReport r = fdm::euroc::ConvertEurocToTum(euroc_dir, out_dir, options);
    const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    std::cout << "euroc_to_tum: read " << r.mav0 << " (" << r.images_listed
              << " images listed), wrote " << r.written << " frames to " << out_dir;
    if (r.without_pose > 0) {
      std::cout << ", skipped " << r.without_pose << " without ground truth";
    }
    std::cout << " in " << s << " s\n"
              << "  camera " << r.sensor.camera.ToString() << "\n";
  } catch (const std::exception& e) {
    std::cerr << "\neuroc_to_tum: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
