// Copyright (c) 2026, fpga_depth_mapper authors. BSD-3-Clause.
//
// bag_to_tum: writes a TUM-layout dataset folder from a rosbag's image,
// camera_info, /tf and (optional) depth topics. See tools/lib/bag_conversion.h.
#include <cstdio>
#include <cstdlib>
#include <iostream>
#include <string>

#include "lib/bag_conversion.h"

namespace {

void Usage(std::ostream& out) {
  out << "usage: bag_to_tum --bag FILE.bag --out DIR [--no-depth] [--pose-tolerance S]\n"
         "                  [topic and frame flags]\n"
         "  --bag FILE.bag         bag to read\n"
         "  --out DIR              TUM-layout folder to write\n"
         "  --no-depth             ignore the depth topic\n"
         "  --pose-tolerance S     max |tf stamp - image stamp| (default 0: equal stamps)\n"
      << fdm::TopicFlagsUsage();
}

}  // namespace

int main(int argc, char** argv) {
  std::string bag, out;
  fdm::BagToTumOptions options;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--help" || a == "-h") {
      Usage(std::cout);
      return 0;
    }
    if (a == "--no-depth") {
      options.read_depth = false;
      continue;
    }
    if (i + 1 >= argc) {
      std::cerr << "bag_to_tum: unknown argument or missing value: '" << a << "'\n";
      Usage(std::cerr);
      return 2;
    }
    const std::string v = argv[++i];
    if (a == "--bag") {
      bag = v;
    } else if (a == "--out") {
      out = v;
    } else if (a == "--pose-tolerance") {
      char* end = nullptr;
      options.pose_tolerance = std::strtod(v.c_str(), &end);
      if (v.empty() || *end != '\0' || !(options.pose_tolerance >= 0)) {
        std::cerr << "bag_to_tum: --pose-tolerance needs a number >= 0, got '" << v << "'\n";
        return 2;
      }
    } else if (!fdm::SetTopicFlag(a, v, &options.topics)) {
      std::cerr << "bag_to_tum: unknown argument '" << a << "'\n";
      Usage(std::cerr);
      return 2;
    }
  }
  if (bag.empty() || out.empty()) {
    std::cerr << "bag_to_tum: --bag and --out are required\n";
    Usage(std::cerr);
    return 2;
  }
  options.progress = [](size_t done, size_t total) {
    if (done == total || done % 25 == 0) {
      std::fprintf(stderr, "\r[bag_to_tum] image %zu/%zu (%3.0f%%)", done, total,
                   total ? 100.0 * done / total : 100.0);
      if (done == total) std::fprintf(stderr, "\n");
    }
  };
  try {
    const fdm::ConversionSummary s = fdm::ConvertBagToTum(bag, out, options);
    std::cout << "bag_to_tum: wrote " << s.frames << " frames (" << s.depth_frames
              << " with depth) to " << out;
    if (s.skipped_no_pose > 0) std::cout << "; " << s.skipped_no_pose << " images had no pose";
    if (s.skipped_other > 0) {
      std::cout << "; " << s.skipped_other << " messages dropped (depth without image or "
                << "stamps out of order)";
    }
    if (s.depth_pixels_dropped > 0) {
      std::cout << "; " << s.depth_pixels_dropped
                << " depth pixels beyond the PNG range stored as unknown";
    }
    std::cout << std::endl;
  } catch (const std::exception& e) {
    std::cerr << "\nbag_to_tum: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
