// Copyright (c) 2026, fpga_depth_mapper authors. BSD-3-Clause.
//
// design_space: the accelerator's design space and the paper's figures from
// recorded workloads. Maps each dataset with the parallel emulation,
// records every update's per-point scan workload (scan_workload.h) and its
// wall time on this CPU, then with the cycle simulation (cycle_simulation.h):
//   OUT/design_space.md       modelled fps for N = 3..8 x 100/125/150 MHz and
//                             the boundary FIFO depth that keeps 99 % of the
//                             updates within 1 ms of their ideal time;
//                             median / p99 per update at the design point
//   OUT/scan_heatmap_<name>.png  scan frequency over the keyframe with the
//                             most updates (paper's Fig. "heatmap")
//   OUT/latency_violin.png    per-update latency: the emulation on this CPU
//                             and the modelled hardware at 100 / 125 MHz
// With --datapath fixed the emulation maps on the fixed datapath and the
// simulation takes its units' pipeline depths (kernel_description.h), and
// design_space.md ends with the fit table: per N the resource estimate
// (lib/resource_estimate.h) at the dataset's image size, whether it fits a
// Z-7020 / Z-7045, and the modelled update time.
// Figures are drawn with OpenCV.
#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <functional>
#include <iostream>
#include <memory>
#include <mutex>
#include <sstream>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "cli.h"
#include "fpga_depth_mapper/cycle_simulation.h"
#include "fpga_depth_mapper/dataset.h"
#include "fpga_depth_mapper/depth_mapper.h"
#include "fpga_depth_mapper/emulation_backend.h"
#include "fpga_depth_mapper/kernel_description.h"
#include "fpga_depth_mapper/param_domain.h"
#include "fpga_depth_mapper/scan_workload.h"
#include "hw/kernel/kernel_config.h"
#include "lib/resource_estimate.h"

namespace {

struct Args {
  std::vector<std::pair<std::string, std::string>> datasets;
  std::string out;
  int frames = 0;
  int threads = 2;
  fdm::Datapath datapath = fdm::Datapath::kFloat;
  bool fit_only = false;
};

// The command line into `a`.
void AddFlags(CLI::App& app, Args* a) {
  fdm::cli::Repeatable(app.add_option_function<std::vector<std::string>>(
                           "--dataset",
                           [a](const std::vector<std::string>& values) {
                             for (const std::string& v : values) {
                               const size_t eq = v.find('=');
                               if (eq == std::string::npos || eq == 0) {
                                 throw CLI::ValidationError("--dataset",
                                                            "expected NAME=DIR, got '" + v + "'");
                               }
                               const std::string name = v.substr(0, eq);
                               // NAME names the figures (scan_heatmap_NAME.png): a
                               // repeated one overwrote the first's.
                               for (const auto& d : a->datasets) {
                                 if (d.first == name) {
                                   throw CLI::ValidationError(
                                       "--dataset", "NAME '" + name +
                                                        "' given twice (it names the figures)");
                                 }
                               }
                               if (name.find('/') != std::string::npos) {
                                 throw CLI::ValidationError("--dataset", "NAME '" + name +
                                                                             "' contains a '/'");
                               }
                               a->datasets.emplace_back(name, v.substr(eq + 1));
                             }
                           },
                           "a TUM-layout dataset (repeatable; NAME labels the figures)"))
      ->required()
      ->type_name("NAME=DIR");
  app.add_option("--out", a->out, "where design_space.md and the PNGs go (created)")
      ->required()
      ->type_name("DIR");
  app.add_option("--frames", a->frames, "first N frames of each dataset (0: all)")
      ->type_name("N")
      ->check(CLI::Range(0, 1 << 30));
  app.add_option("--threads", a->threads, "emulation and simulation threads")
      ->type_name("T")
      ->check(CLI::Range(1, 1024));
  app.add_flag("--fit-only", a->fit_only,
               "skip the N x clock table with its FIFO-depth searches (the slow part): "
               "design point, fit table, figures");
  fdm::cli::AddParsed(app, "--datapath", &a->datapath, fdm::ParseDatapath,
                      "the kernel's arithmetic (hw/README.md \"Fixed-point datapath\")", "float")
      ->type_name("float|fixed");
}

struct UpdateRecord {
  int keyframe_id = -1;
  double wall_ms = 0;
  fdm::ScanWorkload workload;
};

// The emulation, recording each update's workload beside it.
class RecordingBackend : public fdm::MapUpdateBackend {
 public:
  RecordingBackend(int threads, std::vector<UpdateRecord>* out)
      : inner_(fdm::EmulationMode::kParallel, threads), threads_(threads), out_(out) {}
  std::string Name() const override { return inner_.Name(); }
  fdm::MapUpdateResult Update(const fdm::MapUpdateRequest& request,
                              fdm::MapPoint* map_out) override {
    fdm::MapUpdateResult r = inner_.Update(request, map_out);
    UpdateRecord rec;
    rec.wall_ms = r.wall_ms;
    rec.workload = fdm::RecordScanWorkload(request, threads_);
    out_->push_back(std::move(rec));
    return r;
  }

 private:
  fdm::EmulationBackend inner_;
  int threads_;
  std::vector<UpdateRecord>* out_;
};

struct DatasetRun {
  std::string name;
  int width = 0, height = 0;
  fdm::Datapath datapath = fdm::Datapath::kFloat;
  std::vector<UpdateRecord> updates;
};

DatasetRun MapDataset(const std::string& name, const std::string& dir, int frames, int threads,
                      fdm::Datapath datapath) {
  const fdm::TumDataset dataset(dir);
  DatasetRun run;
  run.name = name;
  run.width = dataset.camera().width;
  run.height = dataset.camera().height;
  run.datapath = datapath;
  auto backend = std::make_shared<RecordingBackend>(threads, &run.updates);
  fdm::MappingOptions options;
  fdm::SetDatapath(datapath, &options.params);
  fdm::DepthMapper mapper(dataset.camera(), options, backend);
  const size_t total =
      frames > 0 ? std::min(dataset.size(), static_cast<size_t>(frames)) : dataset.size();
  for (size_t i = 0; i < total; ++i) {
    fdm::Frame f;
    f.timestamp = dataset.frames()[i].timestamp;
    f.image = dataset.LoadImage(i);
    f.camera_to_world = dataset.frames()[i].camera_to_world;
    const size_t before = run.updates.size();
    const fdm::FrameResult r = mapper.ProcessFrame(f);
    if (r.mapped && run.updates.size() == before + 1)
      run.updates.back().keyframe_id = r.keyframe_id;
    std::fprintf(stderr, "\r%s: frame %zu/%zu, %zu updates", name.c_str(), i + 1, total,
                 run.updates.size());
  }
  std::fprintf(stderr, "\n");
  return run;
}

// fn(i) for i in [0, n) on `threads` threads; results land where fn puts them.
void ParallelFor(size_t n, int threads, const std::function<void(size_t)>& fn) {
  std::atomic<size_t> next{0};
  std::vector<std::thread> pool;
  for (int t = 0; t < threads; ++t) {
    pool.emplace_back([&] {
      for (size_t i = next++; i < n; i = next++) fn(i);
    });
  }
  for (auto& t : pool) t.join();
}

double Percentile(std::vector<double> v, double q) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  const size_t k =
      std::min(v.size() - 1, static_cast<size_t>(std::floor(q * (v.size() - 1) + 0.5)));
  return v[k];
}

std::vector<double> ModelledMs(const DatasetRun& run, const fdm::CycleSimConfig& c, int threads,
                               const fdm::KernelDescription& kernel) {
  std::vector<double> ms(run.updates.size());
  ParallelFor(run.updates.size(), threads, [&](size_t i) {
    ms[i] = fdm::SimulateUpdate(c, run.updates[i].workload, kernel).total_ms;
  });
  return ms;
}

std::vector<double> ModelledMs(const DatasetRun& run, const fdm::CycleSimConfig& c, int threads) {
  return ModelledMs(run, c, threads,
                    fdm::DescribeKernel(fdm::kMaxWidth, fdm::kMaxHeight, run.datapath));
}

// The fit table: per design point (N, scan pipelines, FIFO depths: as
// declared, or every FIFO 32 deep) the resource estimate at the dataset's
// image size (the kernel built for that maximum and those depths,
// hw/kernel/kernel_config.h, stream_depths.h), which Zynq devices it fits, and
// the modelled median update time and fps at 100 / 125 / 150 MHz over the
// dataset's updates; then per device and clock the fastest point that fits,
// or, if none does, the one closest to fitting (smallest largest share of a
// resource) and what it lacks.
constexpr double kFitClocks[] = {100.0, 125.0, 150.0};

std::string FitTable(const DatasetRun& run, int threads) {
  std::ostringstream md;
  md << "| N | scan pipelines | FIFOs (boundary / others) | BRAM18K | DSP | LUT | Z-7020 | "
        "Z-7045 |";
  for (double mhz : kFitClocks) md << " ms @ " << mhz << " MHz | fps |";
  md << "\n|---:|---:|---:|---:|---:|---:|---|---|";
  for (size_t i = 0; i < sizeof(kFitClocks) / sizeof(kFitClocks[0]); ++i) md << "---:|---:|";
  md << "\n";
  const fdm::KernelDescription declared =
      fdm::DescribeKernel(run.width, run.height, run.datapath);
  // The Zynq-7020 build: every FIFO 32 deep, in distributed RAM
  // (run_hls.tcl BOUNDARY_DEPTH=32 LOCAL_DEPTH=32 FIFO_STORAGE=lutram).
  fdm::KernelDescription shallow = declared;
  fdm::SetFifoDepths(32, 32, &shallow);
  fdm::SetFifoStorage(fdm::FifoStorage::kLutram, &shallow);
  const fdm::KernelDescription* const variants[] = {&shallow, &declared};
  struct Point {
    int n, lanes;
    std::string depth;
    fdm::ResourceEstimate e;
    double fps[3];
  };
  std::vector<Point> points;
  for (int lanes = 1; lanes <= fdm::kMaxScanPipelines; ++lanes) {
    for (int n : {4, 5, 6, 8, 10, 12, 16}) {
      for (const fdm::KernelDescription* kernel : variants) {
        fdm::ResourceConfig rc;
        rc.slow_ii = n;
        rc.scan_pipelines = lanes;
        const std::string depth =
            std::to_string(kernel->fifo("points_epl").depth) + " / " +
            std::to_string(kernel->fifo("points_checked").depth) +
            (kernel->fifo("points_epl").storage == fdm::FifoStorage::kLutram ? " LUTRAM" : "");
        Point pt{n, lanes, depth, fdm::EstimateResources(*kernel, rc), {0, 0, 0}};
        char line[256];
        std::snprintf(line, sizeof line, "| %d | %d | %s | %lld | %lld | %lld |", n, lanes,
                      depth.c_str(),
                      static_cast<long long>(pt.e.total.bram18k),
                      static_cast<long long>(pt.e.total.dsp),
                      static_cast<long long>(pt.e.total.lut));
        md << line;
        for (const fdm::Device& d : fdm::ZynqDevices()) {
          if (d.name == "Z-7020") md << (pt.e.Fits(d) ? " fits |" : " no |");
        }
        for (const fdm::Device& d : fdm::ZynqDevices()) {
          if (d.name == "Z-7045") md << (pt.e.Fits(d) ? " fits |" : " no |");
        }
        for (size_t ci = 0; ci < 3; ++ci) {
          fdm::CycleSimConfig c;
          c.slow_ii = n;
          c.clock_mhz = kFitClocks[ci];
          c.scan_pipelines = lanes;
          const double median = Percentile(ModelledMs(run, c, threads, *kernel), 0.5);
          pt.fps[ci] = 1000.0 / median;
          std::snprintf(line, sizeof line, " %.2f | %.1f |", median, pt.fps[ci]);
          md << line;
        }
        md << "\n";
        points.push_back(pt);
      }
    }
  }
  md << "\n";
  for (const fdm::Device& d : fdm::ZynqDevices()) {
    for (size_t ci = 0; ci < 3; ++ci) {
      const Point* best = nullptr;
      const Point* closest = nullptr;
      double closest_share = 0;
      for (const Point& pt : points) {
        if (pt.e.Fits(d)) {
          if (best == nullptr || pt.fps[ci] > best->fps[ci]) best = &pt;
          continue;
        }
        const double share = std::max(
            {static_cast<double>(pt.e.total.bram18k) / static_cast<double>(d.bram18k),
             static_cast<double>(pt.e.total.dsp) / static_cast<double>(d.dsp),
             static_cast<double>(pt.e.total.lut) / static_cast<double>(d.lut)});
        if (closest == nullptr || share < closest_share ||
            (share == closest_share && pt.fps[ci] > closest->fps[ci])) {
          closest = &pt;
          closest_share = share;
        }
      }
      char line[400];
      if (best != nullptr) {
        std::snprintf(line, sizeof line,
                      "- %s at %.0f MHz: fastest fitting point N = %d, %d scan pipeline(s), "
                      "FIFOs %s: median %.1f fps\n",
                      d.name.c_str(), kFitClocks[ci], best->n, best->lanes, best->depth.c_str(),
                      best->fps[ci]);
      } else {
        std::snprintf(line, sizeof line,
                      "- %s at %.0f MHz: no point fits; closest N = %d, %d scan pipeline(s), "
                      "FIFOs %s (BRAM18K %lld / %lld, DSP %lld / %lld, LUT %lld / "
                      "%lld): median %.1f fps\n",
                      d.name.c_str(), kFitClocks[ci], closest->n, closest->lanes,
                      closest->depth.c_str(),
                      static_cast<long long>(closest->e.total.bram18k),
                      static_cast<long long>(d.bram18k),
                      static_cast<long long>(closest->e.total.dsp), static_cast<long long>(d.dsp),
                      static_cast<long long>(closest->e.total.lut), static_cast<long long>(d.lut),
                      closest->fps[ci]);
      }
      md << line;
    }
  }
  return md.str();
}

// ------------------------------------------------------------- design space

constexpr int kDepths[] = {32, 64, 128, 256, 512, 1024, 2048, 4096};

struct TableCell {
  double median_ms = 0, p99_ms = 0;
  double share_declared = 0;  // updates within 1 ms of ideal at the declared depths
  int depth = -1;             // -1: no depth reaches the 99 % / 1 ms target (scan bound)
};

// Share of updates within 1 ms of their ideal time with boundary FIFOs of
// `depth` (0 = unbounded).
double ShareWithin1Ms(const DatasetRun& run, fdm::CycleSimConfig c, int depth,
                      const std::vector<double>& ideal_ms, int threads) {
  if (depth == 0) {
    c.unbounded_fifos = true;
  } else {
    c.decoupling_depth = depth;
  }
  const std::vector<double> ms = ModelledMs(run, c, threads);
  // The sequence's first update starts from an empty map (every point
  // scanned over the full range): an initialisation, left out as the paper
  // leaves out its initialisation outliers.
  size_t ok = 0;
  for (size_t i = 1; i < ms.size(); ++i) ok += (ms[i] - ideal_ms[i] <= 1.0) ? 1 : 0;
  return ms.size() < 2 ? 0.0 : static_cast<double>(ok) / (ms.size() - 1);
}

TableCell Cell(const DatasetRun& run, int n, double mhz, int threads) {
  fdm::CycleSimConfig c;
  c.slow_ii = n;
  c.clock_mhz = mhz;
  TableCell cell;
  const std::vector<double> ms = ModelledMs(run, c, threads);
  cell.median_ms = Percentile(ms, 0.5);
  cell.p99_ms = Percentile(ms, 0.99);
  fdm::CycleSimConfig ideal = c;
  ideal.unbounded_fifos = true;
  ideal.scans_take_one_cycle = true;
  ideal.unlimited_memory = false;
  const std::vector<double> ideal_ms = ModelledMs(run, ideal, threads);
  size_t ok = 0;
  for (size_t i = 1; i < ms.size(); ++i) ok += (ms[i] - ideal_ms[i] <= 1.0) ? 1 : 0;
  cell.share_declared = ms.size() < 2 ? 0.0 : static_cast<double>(ok) / (ms.size() - 1);
  // Smallest depth meeting the target (monotone in depth: binary search).
  int lo = 0, hi = static_cast<int>(sizeof(kDepths) / sizeof(kDepths[0])) - 1;
  if (ShareWithin1Ms(run, c, kDepths[hi], ideal_ms, threads) < 0.99) return cell;
  while (lo < hi) {
    const int mid = (lo + hi) / 2;
    if (ShareWithin1Ms(run, c, kDepths[mid], ideal_ms, threads) >= 0.99) {
      hi = mid;
    } else {
      lo = mid + 1;
    }
  }
  cell.depth = kDepths[lo];
  return cell;
}

// ------------------------------------------------------------------ drawing

void Text(cv::Mat& img, const std::string& s, cv::Point org, double scale = 0.45,
          cv::Scalar color = cv::Scalar(20, 20, 20)) {
  cv::putText(img, s, org, cv::FONT_HERSHEY_SIMPLEX, scale, color, 1, cv::LINE_AA);
}

void WritePng(const std::string& path, const cv::Mat& img) {
  if (!cv::imwrite(path, img)) throw std::runtime_error("cannot write " + path);
}

// Scan frequency per keyframe pixel over the updates of the keyframe with
// the most updates.
void DrawHeatmap(const DatasetRun& run, const std::string& path) {
  std::vector<int> ids;
  for (const auto& u : run.updates) ids.push_back(u.keyframe_id);
  int best = -1;
  size_t best_count = 0;
  for (int id : ids) {
    const size_t c = static_cast<size_t>(std::count(ids.begin(), ids.end(), id));
    if (c > best_count) {
      best = id;
      best_count = c;
    }
  }
  cv::Mat freq(run.height, run.width, CV_32F, cv::Scalar(0));
  for (const auto& u : run.updates) {
    if (u.keyframe_id != best) continue;
    for (size_t i = 0; i < u.workload.points(); ++i) {
      if (u.workload.scanned[i])
        freq.at<float>(static_cast<int>(i / run.width), static_cast<int>(i % run.width)) += 1.0f;
    }
  }
  freq /= static_cast<float>(std::max<size_t>(1, best_count));
  double fmax = 0;
  cv::minMaxLoc(freq, nullptr, &fmax);
  cv::Mat u8;
  freq.convertTo(u8, CV_8U, 255.0);
  cv::Mat colour;
  cv::applyColorMap(u8, colour, cv::COLORMAP_JET);
  const int bar = 60, top = 40;
  cv::Mat img(run.height + top + 20, run.width + bar + 20, CV_8UC3, cv::Scalar(255, 255, 255));
  colour.copyTo(img(cv::Rect(10, top, run.width, run.height)));
  for (int y = 0; y < run.height; ++y) {
    const int v = 255 - y * 255 / std::max(1, run.height - 1);
    cv::Mat one(1, 1, CV_8U, cv::Scalar(v)), c;
    cv::applyColorMap(one, c, cv::COLORMAP_JET);
    cv::line(img, cv::Point(run.width + 20, top + y), cv::Point(run.width + 35, top + y),
             cv::Scalar(c.at<cv::Vec3b>(0, 0)));
  }
  Text(img, "1.0", cv::Point(run.width + 38, top + 10));
  Text(img, "0.5", cv::Point(run.width + 38, top + run.height / 2));
  Text(img, "0.0", cv::Point(run.width + 38, top + run.height));
  char title[200];
  std::snprintf(title, sizeof title,
                "%s: scan frequency per keyframe pixel, keyframe %d, %zu updates (max %.2f)",
                run.name.c_str(), best, best_count, fmax);
  Text(img, title, cv::Point(10, 25), 0.5);
  WritePng(path, img);
}

struct Series {
  std::string label;
  cv::Scalar colour;
  std::vector<double> values;
};

// One panel of violins (Gaussian KDE, Silverman's bandwidth) with median
// (thin orange) and mean (thick white) bars and min / max ticks, as the
// paper's Fig. "violins".
void DrawViolins(cv::Mat& img, cv::Rect box, const std::string& title,
                 const std::vector<Series>& series) {
  cv::rectangle(img, box, cv::Scalar(120, 120, 120));
  double vmax = 1;
  for (const auto& s : series) {
    for (double v : s.values) vmax = std::max(vmax, v);
  }
  const double step = vmax > 200 ? 50 : vmax > 80 ? 20 : vmax > 40 ? 10 : 5;
  vmax = std::ceil(vmax * 1.05 / step) * step;
  auto ypix = [&](double v) {
    return box.y + box.height - static_cast<int>(std::lround(v / vmax * (box.height - 10)));
  };
  for (double t = 0; t <= vmax + 1e-9; t += step) {
    const int y = ypix(t);
    cv::line(img, cv::Point(box.x, y), cv::Point(box.x + box.width, y), cv::Scalar(225, 225, 225));
    Text(img, std::to_string(static_cast<int>(t)), cv::Point(box.x - 34, y + 4), 0.4);
  }
  Text(img, title, cv::Point(box.x, box.y - 8), 0.5);
  const int slot = box.width / static_cast<int>(series.size());
  for (size_t k = 0; k < series.size(); ++k) {
    const Series& s = series[k];
    const int cx = box.x + slot * static_cast<int>(k) + slot / 2;
    Text(img, s.label, cv::Point(cx - slot / 2 + 6, box.y + box.height + 18), 0.4);
    if (s.values.empty()) continue;
    double mean = 0;
    for (double v : s.values) mean += v;
    mean /= s.values.size();
    double var = 0;
    for (double v : s.values) var += (v - mean) * (v - mean);
    const double sd = std::sqrt(var / s.values.size());
    const double lo = *std::min_element(s.values.begin(), s.values.end());
    const double hi = *std::max_element(s.values.begin(), s.values.end());
    const double bw =
        std::max(0.02 * vmax / 10, 1.06 * std::max(sd, 1e-3) * std::pow(s.values.size(), -0.2));
    // Density along the pixel rows between min and max.
    const int y_lo = ypix(lo), y_hi = ypix(hi);
    std::vector<double> dens;
    double dmax = 0;
    for (int y = y_hi; y <= y_lo; ++y) {
      const double v = (box.y + box.height - y) * vmax / (box.height - 10);
      double d = 0;
      for (double x : s.values) d += std::exp(-0.5 * (v - x) * (v - x) / (bw * bw));
      dens.push_back(d);
      dmax = std::max(dmax, d);
    }
    const double half = slot * 0.42;
    std::vector<cv::Point> left, right;
    for (int y = y_hi; y <= y_lo; ++y) {
      const int w =
          static_cast<int>(std::lround(half * dens[static_cast<size_t>(y - y_hi)] / dmax));
      left.emplace_back(cx - std::max(w, 1), y);
      right.emplace_back(cx + std::max(w, 1), y);
    }
    std::vector<cv::Point> poly(left.begin(), left.end());
    poly.insert(poly.end(), right.rbegin(), right.rend());
    cv::fillPoly(img, std::vector<std::vector<cv::Point>>{poly}, s.colour, cv::LINE_AA);
    cv::line(img, cv::Point(cx, y_hi), cv::Point(cx, y_lo), cv::Scalar(60, 60, 60));
    cv::line(img, cv::Point(cx - 10, y_hi), cv::Point(cx + 10, y_hi), cv::Scalar(60, 60, 60));
    cv::line(img, cv::Point(cx - 10, y_lo), cv::Point(cx + 10, y_lo), cv::Scalar(60, 60, 60));
    const int ym = ypix(mean), ymed = ypix(Percentile(s.values, 0.5));
    cv::line(img, cv::Point(cx - 18, ym), cv::Point(cx + 18, ym), cv::Scalar(255, 255, 255), 3);
    cv::line(img, cv::Point(cx - 18, ymed), cv::Point(cx + 18, ymed), cv::Scalar(0, 140, 255), 1);
    char m[64];
    std::snprintf(m, sizeof m, "med %.1f", Percentile(s.values, 0.5));
    Text(img, m, cv::Point(cx + 20, ymed + 4), 0.38);
  }
}

int Run(const Args& args) {
  if (std::system(("mkdir -p '" + args.out + "'").c_str()) != 0) {
    throw std::runtime_error("cannot create " + args.out);
  }
  std::vector<DatasetRun> runs;
  for (const auto& d : args.datasets) {
    runs.push_back(MapDataset(d.first, d.second, args.frames, args.threads, args.datapath));
    if (runs.back().updates.empty()) throw std::runtime_error(d.second + ": no map updates");
  }
  std::ostringstream md;
  md << "# Design space (cycle simulation over recorded workloads; a model, not hardware)\n\n";
  md << "Generated by `design_space";
  for (const auto& d : args.datasets) md << " --dataset " << d.first << "=...";
  if (args.frames > 0) md << " --frames " << args.frames;
  md << " --datapath " << fdm::DatapathName(args.datapath);
  if (args.fit_only) md << " --fit-only";
  md << "`. Ports 0.8 GB/s each, the declared FIFO depths unless stated. "
        "\"depth 99 %\": the smallest slow/fast boundary FIFO depth (points_epl, "
        "points_bypass, points_scanned) with which 99 % of the updates finish within 1 ms of "
        "their ideal time (cache load + N per point + fill), the sequence's first update (empty "
        "map, full-range scans) left out as an initialisation; \"-\": none up to 4096 does (the "
        "scan load "
        "itself exceeds N per point in more than 1 % of the updates: scan bound). \"within 1 ms\": "
        "the share of updates within 1 ms of their ideal with the declared depths.\n\n";
  for (const DatasetRun& run : runs) {
    std::fprintf(stderr, "%s: design space over %zu updates\n", run.name.c_str(),
                 run.updates.size());
    {
      fdm::CycleSimConfig design;
      const std::vector<double> ms = ModelledMs(run, design, args.threads);
      fdm::CycleSimConfig c125 = design;
      c125.clock_mhz = 125;
      const std::vector<double> ms125 = ModelledMs(run, c125, args.threads);
      char line[400];
      std::snprintf(
          line, sizeof line,
          "## %s (%dx%d, %zu updates)\n\nDesign point (N = 5, declared FIFOs): 100 MHz "
          "median %.3f ms, p99 %.3f ms, max %.3f ms; 125 MHz median %.3f ms, p99 "
          "%.3f ms. Emulation on this CPU (parallel, %d threads): median %.1f ms, p99 "
          "%.1f ms.\n\n",
          run.name.c_str(), run.width, run.height, run.updates.size(), Percentile(ms, 0.5),
          Percentile(ms, 0.99), Percentile(ms, 1.0), Percentile(ms125, 0.5),
          Percentile(ms125, 0.99), args.threads,
          [&] {
            std::vector<double> w;
            for (const auto& u : run.updates) w.push_back(u.wall_ms);
            return Percentile(w, 0.5);
          }(),
          [&] {
            std::vector<double> w;
            for (const auto& u : run.updates) w.push_back(u.wall_ms);
            return Percentile(w, 0.99);
          }());
      md << line;
    }
    if (!args.fit_only) {
      md << "| N (cycles/point) | 100 MHz fps (median) | within 1 ms | depth 99 % | 125 MHz fps | "
            "within 1 ms | depth 99 % | 150 MHz fps | within 1 ms | depth 99 % |\n"
            "|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|\n";
      for (int n = 3; n <= 8; ++n) {
        md << "| " << n << " |";
        for (double mhz : {100.0, 125.0, 150.0}) {
          const TableCell cell = Cell(run, n, mhz, args.threads);
          char c[96];
          std::snprintf(c, sizeof c, " %.1f | %.0f %% | %s |", 1000.0 / cell.median_ms,
                        100.0 * cell.share_declared,
                        cell.depth > 0 ? std::to_string(cell.depth).c_str() : "-");
          md << c;
          std::fprintf(stderr, "  N %d, %.0f MHz: median %.3f ms, depth %d\n", n, mhz, cell.median_ms,
                       cell.depth);
        }
        md << "\n";
      }
    }
    md << "\nFit (" << fdm::DatapathName(run.datapath) << " datapath; resource estimate at "
       << run.width << "x" << run.height << " (estimate_resources --max-size " << run.width
       << "x" << run.height << "); FIFOs \"boundary / others\": the three slow/fast "
          "boundary FIFOs and all the others, as declared or every one 32 deep (the "
          "kernel's FDM_DEPTH_BOUNDARY / FDM_DEPTH_LOCAL)):\n\n"
       << FitTable(run, args.threads);
    md << "\n![scan heatmap](scan_heatmap_" << run.name << ".png)\n\n";
    DrawHeatmap(run, args.out + "/scan_heatmap_" + run.name + ".png");
  }
  // Violins: one panel per dataset.
  const int panel_w = 420, panel_h = 420, margin = 60;
  cv::Mat img(panel_h + 2 * margin + 20,
              static_cast<int>(runs.size()) * (panel_w + margin) + margin, CV_8UC3,
              cv::Scalar(255, 255, 255));
  for (size_t k = 0; k < runs.size(); ++k) {
    const DatasetRun& run = runs[k];
    std::vector<Series> series(3);
    series[0] = {"emulation (CPU)", cv::Scalar(80, 80, 200), {}};
    for (const auto& u : run.updates) series[0].values.push_back(u.wall_ms);
    fdm::CycleSimConfig c;
    series[1] = {"model 100 MHz", cv::Scalar(200, 130, 60), ModelledMs(run, c, args.threads)};
    c.clock_mhz = 125;
    series[2] = {"model 125 MHz", cv::Scalar(90, 170, 90), ModelledMs(run, c, args.threads)};
    const cv::Rect box(margin + static_cast<int>(k) * (panel_w + margin), margin, panel_w, panel_h);
    DrawViolins(img, box, run.name + ": ms per map update", series);
  }
  Text(img, "white: mean, orange: median, ticks: min / max; modelled: N = 5, declared FIFOs",
       cv::Point(margin, img.rows - 12), 0.42);
  WritePng(args.out + "/latency_violin.png", img);
  md << "![latency violin](latency_violin.png)\n";
  std::ofstream f(args.out + "/design_space.md");
  f << md.str();
  if (!f) throw std::runtime_error("cannot write " + args.out + "/design_space.md");
  std::cout << md.str();
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  Args args;
  auto app = fdm::cli::MakeApp(
      "design_space",
      "The accelerator's design space and the paper's figures from recorded workloads: "
      "design_space.md (modelled fps for N = 3..8 x 100/125/150 MHz, boundary FIFO depth), "
      "scan_heatmap_<name>.png and latency_violin.png in OUT.");
  AddFlags(*app, &args);
  return fdm::cli::Main(*app, argc, argv, [&] { return Run(args); });
}
