// Copyright (c) 2026, fpga_depth_mapper authors. BSD-3-Clause.
//
// estimate_resources: an ESTIMATE of the accelerator's BRAM18K, DSP48E1 and
// LUTs per unit, FIFO and array (tools/lib/resource_estimate.h), beside the
// paper's post-implementation totals and the Z-7045 / Z-7020 capacities, and
// which design points (maximum image size, boundary FIFO depth, N) fit each
// device, on the float or the fixed datapath (--datapath; a last table
// compares the two unit by unit). Not a synthesis result.
#include <cstdio>
#include <cstdlib>
#include <iostream>
#include <string>
#include <vector>

#include "cli.h"
#include "fpga_depth_mapper/kernel_description.h"
#include "fpga_depth_mapper/param_domain.h"
#include "hw/kernel/kernel_config.h"
#include "lib/resource_estimate.h"

namespace {

bool ParseSize(const std::string& s, int* w, int* h) {
  const size_t x = s.find('x');
  if (x == std::string::npos) return false;
  char* end = nullptr;
  *w = static_cast<int>(std::strtol(s.c_str(), &end, 10));
  if (end != s.c_str() + x) return false;
  *h = static_cast<int>(std::strtol(s.c_str() + x + 1, &end, 10));
  return *end == '\0' && *w > 0 && *h > 0;
}

}  // namespace

int main(int argc, char** argv) {
  fdm::ResourceConfig config;
  const fdm::KernelDescription built = fdm::DescribeKernel();
  int width = built.max_width, height = built.max_height;
  bool pow2 = false;
  fdm::Datapath datapath = fdm::Datapath::kFloat;
  auto app = fdm::cli::MakeApp(
      "estimate_resources",
      "Prints a per-unit table of BRAM18K, DSP48E1 and LUTs, the totals beside the paper's and "
      "the devices', and which design points fit the Z-7045 and the Z-7020. An estimate, not "
      "synthesis.");
  app->add_option("--slow-ii", config.slow_ii, "cycles per point of the slow-rate units")
      ->type_name("N")
      ->check(CLI::Range(1, 1 << 20));
  app->add_option_function<std::string>(
         "--max-size",
         [&](const std::string& s) {
           if (!ParseSize(s, &width, &height)) {
             throw CLI::ValidationError("--max-size", "expected WxH, got '" + s + "'");
           }
           // The kernel's own bound, at parse time (it was refused late, exit 1).
           if (width < fdm::kMinWidth || height < fdm::kMinHeight || width > 0xFFFF ||
               height > 0xFFFF) {
             throw CLI::ValidationError(
                 "--max-size", "'" + s + "': each side must be in [" +
                                   std::to_string(fdm::kMinWidth) + ", 65535]");
           }
         },
         "maximum image size the arrays are built for (default: the kernel's kMaxWidth x "
         "kMaxHeight)")
      ->type_name("WxH");
  app->add_option("--decoupling-depth", config.decoupling_depth,
                  "depth of the slow/fast boundary FIFOs (0: as declared)")
      ->type_name("D")
      ->check(CLI::Range(0, 1 << 24));
  int local_depth = 0;
  app->add_option("--local-depth", local_depth,
                  "depth of the same-rate FIFOs, every FIFO but the three at the slow/fast "
                  "boundary (0: as declared; stream_depths.h FDM_DEPTH_LOCAL)")
      ->type_name("D")
      ->check(CLI::Range(0, 1 << 24));
  app->add_flag("--pow2", pow2,
                "BRAM depths rounded up to a power of two, as HLS's csynth report counts them "
                "(default: exact depths in whole blocks, as Vivado builds them)");
  app->add_option("--scan-pipelines", config.scan_pipelines,
                  "scan pipelines (Generate Scan Points .. Loop Processing Unit), 1 or 2")
      ->type_name("P")
      ->check(CLI::Range(1, 2));
  fdm::FifoStorage storage = fdm::FifoStorage::kAuto;
  fdm::cli::AddParsed(*app, "--fifo-storage", &storage, fdm::ParseFifoStorage,
                      "where the FIFOs are stored: auto (shift registers if shallow, else BRAM) "
                      "or lutram (distributed RAM, hw/kernel/stream_depths.h "
                      "FDM_FIFO_STORAGE_LUTRAM)",
                      "auto")
      ->type_name("auto|lutram");
  fdm::cli::AddParsed(*app, "--datapath", &datapath, fdm::ParseDatapath,
                      "the kernel's arithmetic (hw/README.md \"Fixed-point datapath\")", "float")
      ->type_name("float|fixed");
  return fdm::cli::Main(*app, argc, argv, [&] {
    config.pow2_depth = pow2;
    auto describe = [&](int w, int h, fdm::Datapath d, int local, fdm::FifoStorage st) {
      fdm::KernelDescription k = fdm::DescribeKernel(w, h, d);
      fdm::SetFifoDepths(0, local, &k);
      fdm::SetFifoStorage(st, &k);
      return k;
    };
    const fdm::KernelDescription kernel = describe(width, height, datapath, local_depth, storage);
    const fdm::ResourceEstimate e = fdm::EstimateResources(kernel, config);
    std::printf(
        "# Resource ESTIMATE (not synthesis): %s datapath, max image %dx%d, N = %d, %d scan "
        "pipeline(s), boundary FIFOs %s, other FIFOs %s, FIFO storage %s, BRAM depth %s\n\n",
        fdm::DatapathName(datapath), width, height, config.slow_ii, config.scan_pipelines,
        config.decoupling_depth > 0 ? std::to_string(config.decoupling_depth).c_str()
                                    : "as declared",
        local_depth > 0 ? std::to_string(local_depth).c_str() : "as declared",
        fdm::FifoStorageName(storage), config.pow2_depth ? "rounded to 2^k" : "exact");
    std::printf("| part | BRAM18K | DSP | LUT | FF |\n|---|---:|---:|---:|---:|\n");
    for (const fdm::ResourceLine& l : e.lines) {
      if (l.bram18k == 0 && l.dsp == 0 && l.lut == 0 && l.ff == 0) continue;
      std::printf("| %s | %lld | %lld | %lld | %lld |\n", l.name.c_str(),
                  static_cast<long long>(l.bram18k), static_cast<long long>(l.dsp),
                  static_cast<long long>(l.lut), static_cast<long long>(l.ff));
    }
    std::printf("| **estimate total** | **%lld** | **%lld** | **%lld** | **%lld** |\n",
                static_cast<long long>(e.total.bram18k), static_cast<long long>(e.total.dsp),
                static_cast<long long>(e.total.lut), static_cast<long long>(e.total.ff));
    const fdm::Device paper = fdm::PaperTotals();
    std::printf("| %s | %lld | %lld | %lld | - |\n", paper.name.c_str(),
                static_cast<long long>(paper.bram18k), static_cast<long long>(paper.dsp),
                static_cast<long long>(paper.lut));
    for (const fdm::Device& d : fdm::ZynqDevices()) {
      std::printf("| %s available | %lld | %lld | %lld | %lld |\n", d.name.c_str(),
                  static_cast<long long>(d.bram18k), static_cast<long long>(d.dsp),
                  static_cast<long long>(d.lut), static_cast<long long>(d.ff));
    }

    // Which design points fit.
    std::printf("\n## Design points (estimate; \"fits\" = every resource within the device)\n\n");
    std::printf("| max image | FIFOs (boundary / others) | N | BRAM18K | DSP | LUT |");
    for (const fdm::Device& d : fdm::ZynqDevices()) std::printf(" %s |", d.name.c_str());
    std::printf("\n|---|---:|---:|---:|---:|---:|");
    for (size_t i = 0; i < fdm::ZynqDevices().size(); ++i) std::printf("---|");
    std::printf("\n");
    const int sizes[][2] = {{320, 240}, {640, 480}, {752, 480}};
    // Every FIFO 32 deep (shift registers, or distributed RAM), or the
    // boundary at 256 / 1024 with the others as declared.
    struct Fifos {
      int boundary, local;
      fdm::FifoStorage storage;
    };
    const Fifos depths[] = {{32, 32, fdm::FifoStorage::kAuto},
                            {32, 32, fdm::FifoStorage::kLutram},
                            {256, 0, fdm::FifoStorage::kAuto},
                            {1024, 0, fdm::FifoStorage::kAuto}};
    for (const auto& s : sizes) {
      for (const Fifos& depth : depths) {
        for (int n : {5, 8, 10, 12, 16}) {
          fdm::ResourceConfig c = config;
          c.decoupling_depth = depth.boundary;
          c.slow_ii = n;
          const fdm::ResourceEstimate p = fdm::EstimateResources(
              describe(s[0], s[1], datapath, depth.local, depth.storage), c);
          std::string others = depth.local > 0 ? std::to_string(depth.local) : "declared";
          if (depth.storage == fdm::FifoStorage::kLutram) others += " LUTRAM";
          std::printf("| %dx%d | %d / %s | %d | %lld | %lld | %lld |", s[0], s[1], depth.boundary,
                      others.c_str(), n,
                      static_cast<long long>(p.total.bram18k), static_cast<long long>(p.total.dsp),
                      static_cast<long long>(p.total.lut));
          for (const fdm::Device& d : fdm::ZynqDevices()) {
            std::printf(" %s |", p.Fits(d) ? "fits" : "no");
          }
          std::printf("\n");
        }
      }
    }

    // The two datapaths side by side (the units whose arithmetic differs,
    // and the totals), at this configuration.
    const fdm::ResourceEstimate fl = fdm::EstimateResources(
        describe(width, height, fdm::Datapath::kFloat, local_depth, storage), config);
    const fdm::ResourceEstimate fx = fdm::EstimateResources(
        describe(width, height, fdm::Datapath::kFixed, local_depth, storage), config);
    std::printf("\n## float vs fixed datapath (estimate)\n\n");
    std::printf("| part | float DSP | fixed DSP | float LUT | fixed LUT | float BRAM18K | fixed BRAM18K |\n");
    std::printf("|---|---:|---:|---:|---:|---:|---:|\n");
    for (size_t i = 0; i < fl.lines.size() && i < fx.lines.size(); ++i) {
      const fdm::ResourceLine& a = fl.lines[i];
      const fdm::ResourceLine& b = fx.lines[i];
      if (a.dsp == b.dsp && a.lut == b.lut && a.bram18k == b.bram18k) continue;
      std::printf("| %s | %lld | %lld | %lld | %lld | %lld | %lld |\n", a.name.c_str(),
                  static_cast<long long>(a.dsp), static_cast<long long>(b.dsp),
                  static_cast<long long>(a.lut), static_cast<long long>(b.lut),
                  static_cast<long long>(a.bram18k), static_cast<long long>(b.bram18k));
    }
    std::printf("| **total** | **%lld** | **%lld** | **%lld** | **%lld** | **%lld** | **%lld** |\n",
                static_cast<long long>(fl.total.dsp), static_cast<long long>(fx.total.dsp),
                static_cast<long long>(fl.total.lut), static_cast<long long>(fx.total.lut),
                static_cast<long long>(fl.total.bram18k), static_cast<long long>(fx.total.bram18k));
    std::printf("\nfixed / float: DSP %.0f %%, LUT %.0f %%, BRAM18K %.0f %%\n",
                100.0 * static_cast<double>(fx.total.dsp) / static_cast<double>(fl.total.dsp),
                100.0 * static_cast<double>(fx.total.lut) / static_cast<double>(fl.total.lut),
                100.0 * static_cast<double>(fx.total.bram18k) /
                    static_cast<double>(fl.total.bram18k));
    return fdm::cli::kOk;
  });
}
