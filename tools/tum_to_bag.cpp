// Copyright (c) 2026, fpga_depth_mapper authors. BSD-3-Clause.
//
// tum_to_bag: writes a TUM-layout dataset folder as a rosbag (mono8 images,
// raw or as JPEG / PNG CompressedImage, camera_info, /tf world -> camera optical frame, optional 32FC1 GT depth).
// See tools/lib/bag_conversion.h for the bag contents.
#include <cstdio>
#include <cstdlib>
#include <iostream>
#include <string>

#include "lib/bag_conversion.h"

namespace {

void Usage(std::ostream& out) {
  out << "usage: tum_to_bag --dataset DIR --out FILE.bag [--no-depth] [--compression "
         "none|lz4|bz2]\n"
         "                  [--image-format raw|jpeg|png] [--jpeg-quality Q] [--tolerance S]\n"
         "                  [topic and frame flags]\n"
         "  --dataset DIR          TUM-layout folder (rgb.txt, groundtruth.txt, camera.txt, "
         "[depth.txt])\n"
         "  --out FILE.bag         bag to write (replaced when complete; a failed run leaves\n"
         "                         no partial bag)\n"
         "  --no-depth             do not write the ground-truth depth topic\n"
         "  --compression C        chunk compression (default none)\n"
         "  --image-format F       raw (sensor_msgs/Image, default) or jpeg / png\n"
         "                         (sensor_msgs/CompressedImage on <image topic>/compressed)\n"
         "  --jpeg-quality Q       1..100 (default 95)\n"
         "  --tolerance S          image <-> pose / depth association (default 0.02 s)\n"
      << fdm::TopicFlagsUsage();
}

}  // namespace

int main(int argc, char** argv) {
  std::string dataset, out;
  fdm::TumToBagOptions options;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--help" || a == "-h") {
      Usage(std::cout);
      return 0;
    }
    if (a == "--no-depth") {
      options.write_depth = false;
      continue;
    }
    if (i + 1 >= argc) {
      std::cerr << "tum_to_bag: unknown argument or missing value: '" << a << "'\n";
      Usage(std::cerr);
      return 2;
    }
    const std::string v = argv[++i];
    if (a == "--dataset") {
      dataset = v;
    } else if (a == "--out") {
      out = v;
    } else if (a == "--compression") {
      options.compression = v;
      try {
        fdm::ValidateBagCompression(v);
      } catch (const std::invalid_argument& e) {
        std::cerr << "tum_to_bag: --compression: " << e.what() << "\n";
        return 2;
      }
    } else if (a == "--image-format") {
      options.image_format = v;
      try {
        fdm::ValidateBagImageFormat(v);
      } catch (const std::invalid_argument& e) {
        std::cerr << "tum_to_bag: --image-format: " << e.what() << "\n";
        return 2;
      }
    } else if (a == "--jpeg-quality") {
      char* end = nullptr;
      const long q = std::strtol(v.c_str(), &end, 10);
      if (v.empty() || *end != '\0' || q < 1 || q > 100) {
        std::cerr << "tum_to_bag: --jpeg-quality needs an integer in 1..100, got '" << v << "'\n";
        return 2;
      }
      options.jpeg_quality = static_cast<int>(q);
    } else if (a == "--tolerance") {
      char* end = nullptr;
      options.association_tolerance = std::strtod(v.c_str(), &end);
      if (v.empty() || *end != '\0' || !(options.association_tolerance >= 0)) {
        std::cerr << "tum_to_bag: --tolerance needs a number >= 0, got '" << v << "'\n";
        return 2;
      }
    } else if (!fdm::SetTopicFlag(a, v, &options.topics)) {
      std::cerr << "tum_to_bag: unknown argument '" << a << "'\n";
      Usage(std::cerr);
      return 2;
    }
  }
  if (dataset.empty() || out.empty()) {
    std::cerr << "tum_to_bag: --dataset and --out are required\n";
    Usage(std::cerr);
    return 2;
  }
  options.progress = [](size_t done, size_t total) {
    if (done == total || done % 25 == 0) {
      std::fprintf(stderr, "\r[tum_to_bag] frame %zu/%zu (%3.0f%%)", done, total,
                   100.0 * done / total);
      if (done == total) std::fprintf(stderr, "\n");
    }
  };
  try {
    const fdm::ConversionSummary s = fdm::ConvertTumToBag(dataset, out, options);
    std::cout << "tum_to_bag: wrote " << s.frames << " frames (" << s.depth_frames
              << " with depth) to " << out;
    if (s.skipped_no_pose > 0) {
      std::cout << "; " << s.skipped_no_pose << " images without a pose were left out";
    }
    std::cout << std::endl;
  } catch (const std::exception& e) {
    std::cerr << "\ntum_to_bag: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
