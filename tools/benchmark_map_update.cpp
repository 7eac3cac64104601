// Copyright (c) 2026, fpga_depth_mapper authors. BSD-3-Clause.
//
// benchmark_map_update: times one real map update on every backend, in one
// run, and prints the times and their ratios (BENCHMARKS.md).
//
// The update is taken from a dataset: the mapper runs with the emulation
// until its --frame-th map update, whose request (the
// keyframe map, both images, the parameter block) is recorded and replayed
// --repeats times on each backend. All outputs are checked to be
// byte-identical to the dataflow emulation's.
//
//   benchmark_map_update --dataset DIR [--frame N=20] [--repeats R=5]
//       [--threads-list 1,2,4] [--no-device-model] [--markdown FILE] [--datapath float|fixed]

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <iostream>
#include <memory>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "cli.h"
#include "fpga_depth_mapper/backend_factory.h"
#include "fpga_depth_mapper/cycle_simulation.h"
#include "fpga_depth_mapper/dataset.h"
#include "fpga_depth_mapper/depth_mapper.h"
#include "fpga_depth_mapper/emulation_backend.h"
#include "fpga_depth_mapper/param_domain.h"
#include "fpga_depth_mapper/scan_workload.h"

namespace {

// A copy of one update request with owned buffers.
struct RecordedRequest {
  fdm::ParamBlock params{};
  std::vector<fdm::MapPoint> map_in;
  std::vector<uint8_t> keyframe_image, frame_image;
  bool valid = false;

  fdm::MapUpdateRequest View() const {
    fdm::MapUpdateRequest r;
    r.params = &params;
    r.map_in = map_in.data();
    r.keyframe_image = keyframe_image.data();
    r.frame_image = frame_image.data();
    return r;
  }
};

// Forwards to an inner backend and records the request of update number
// `record_index` (0-based).
class RecordingBackend : public fdm::MapUpdateBackend {
 public:
  RecordingBackend(std::shared_ptr<fdm::MapUpdateBackend> inner, int record_index)
      : inner_(std::move(inner)), record_index_(record_index) {}
  std::string Name() const override { return inner_->Name(); }
  fdm::MapUpdateResult Update(const fdm::MapUpdateRequest& request,
                              fdm::MapPoint* map_out) override {
    if (count_++ == record_index_) {
      const size_t n = static_cast<size_t>(request.params->width) * request.params->height;
      recorded_.params = *request.params;
      recorded_.map_in.assign(request.map_in, request.map_in + n);
      recorded_.keyframe_image.assign(request.keyframe_image, request.keyframe_image + n);
      recorded_.frame_image.assign(request.frame_image, request.frame_image + n);
      recorded_.valid = true;
    }
    return inner_->Update(request, map_out);
  }
  const RecordedRequest& recorded() const { return recorded_; }

 private:
  std::shared_ptr<fdm::MapUpdateBackend> inner_;
  int record_index_;
  int count_ = 0;
  RecordedRequest recorded_;
};

struct Args {
  std::string dataset, markdown;
  int frame = 20, repeats = 5;
  std::vector<int> threads = {1, 2, 4};
  bool device_model = true;
  fdm::Datapath datapath = fdm::Datapath::kFloat;
};

// The command line into `a`.
void AddFlags(CLI::App& app, Args* a) {
  app.add_option("--dataset", a->dataset, "TUM-layout dataset")->required()->type_name("DIR");
  app.add_option("--frame", a->frame, "the map update recorded and timed")
      ->type_name("N")
      ->check(CLI::Range(1, 1 << 30));
  app.add_option("--repeats", a->repeats, "timed runs per backend")
      ->type_name("R")
      ->check(CLI::Range(1, 1 << 30));
  app.add_option("--threads-list", a->threads, "thread counts of the parallel emulation")
      ->type_name("1,2,4")
      ->delimiter(',')
      ->multi_option_policy(CLI::MultiOptionPolicy::TakeAll)
      ->allow_extra_args(false)
      ->check(CLI::Range(1, 1 << 16));
  app.add_flag(
      "--no-device-model", [a](int64_t) { a->device_model = false; },
      "do not time the device model");
  app.add_option("--markdown", a->markdown, "the table as Markdown")->type_name("FILE");
  fdm::cli::AddParsed(app, "--datapath", &a->datapath, fdm::ParseDatapath,
                      "the kernel's arithmetic of the recorded update", "float")
      ->type_name("float|fixed");
}

struct Timing {
  std::string name;
  double median_ms = 0, min_ms = 0;
  bool identical = false;
};

double Median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.size() % 2 ? v[v.size() / 2] : 0.5 * (v[v.size() / 2 - 1] + v[v.size() / 2]);
}

Timing TimeBackend(const std::string& name, fdm::MapUpdateBackend& backend,
                   const RecordedRequest& request, const std::vector<fdm::MapPoint>& reference,
                   int repeats) {
  std::vector<fdm::MapPoint> out(request.map_in.size());
  std::vector<double> ms;
  Timing t;
  t.name = name;
  t.identical = true;
  for (int r = 0; r < repeats; ++r) {
    std::memset(static_cast<void*>(out.data()), 0xA5, out.size() * sizeof(fdm::MapPoint));
    const auto t0 = std::chrono::steady_clock::now();
    const fdm::MapUpdateResult result = backend.Update(request.View(), out.data());
    const auto t1 = std::chrono::steady_clock::now();
    ms.push_back(std::chrono::duration<double, std::milli>(t1 - t0).count());
    if (result.fell_back) {
      throw std::runtime_error(name + " fell back to the emulation: " + result.note);
    }
    if (!reference.empty() &&
        std::memcmp(out.data(), reference.data(), out.size() * sizeof(fdm::MapPoint)) != 0) {
      t.identical = false;
    }
    std::fprintf(stderr, "\r  %-24s run %d/%d  %.1f ms   ", name.c_str(), r + 1, repeats,
                 ms.back());
  }
  std::fprintf(stderr, "\n");
  t.median_ms = Median(ms);
  t.min_ms = *std::min_element(ms.begin(), ms.end());
  return t;
}

}  // namespace

int main(int argc, char** argv) {
  Args args;
  auto app = fdm::cli::MakeApp(
      "benchmark_map_update",
      "Runs the mapper on DIR (TUM layout) with the emulation until its N-th map update, records "
      "that update and times it R times on the dataflow emulation, the concurrent emulation (one "
      "thread per dataflow process, bounded FIFOs), the parallel emulation at each thread count "
      "and the device model; checks that all outputs are byte-identical.");
  AddFlags(*app, &args);
  return fdm::cli::Main(*app, argc, argv, [&] {
    fdm::TumDataset dataset(args.dataset);
    // 1. Run the mapper up to the recorded update.
    auto recorder = std::make_shared<RecordingBackend>(
        std::make_shared<fdm::EmulationBackend>(fdm::EmulationMode::kParallel, 0), args.frame - 1);
    fdm::MappingOptions mapping;
    fdm::SetDatapath(args.datapath, &mapping.params);
    fdm::DepthMapper mapper(dataset.camera(), mapping, recorder);
    const int n = static_cast<int>(dataset.size());
    for (int i = 0; i < n && !recorder->recorded().valid; ++i) {
      fdm::Frame f;
      f.timestamp = dataset.frames()[i].timestamp;
      f.image = dataset.LoadImage(i);
      f.camera_to_world = dataset.frames()[i].camera_to_world;
      mapper.ProcessFrame(f);
      std::fprintf(stderr, "\rpreparing: frame %d (recording update %d)", i + 1, args.frame);
    }
    std::fprintf(stderr, "\n");
    const RecordedRequest& request = recorder->recorded();
    if (!request.valid) {
      throw std::runtime_error("the dataset has fewer than " + std::to_string(args.frame) +
                               " map updates");
    }

    // 2. The reference output and its statistics (dataflow emulation).
    fdm::EmulationBackend dataflow(fdm::EmulationMode::kDataflow);
    std::vector<fdm::MapPoint> reference(request.map_in.size());
    const fdm::MapUpdateResult ref = dataflow.Update(request.View(), reference.data());
    const fdm::CycleSimResult model = fdm::SimulateUpdateExplained(
        fdm::CycleSimConfig{}, fdm::RecordScanWorkload(request.View(), 2));

    // 3. Time every backend.
    std::vector<Timing> timings;
    timings.push_back(
        TimeBackend("emulation dataflow", dataflow, request, reference, args.repeats));
    {
      fdm::EmulationBackend concurrent(fdm::EmulationMode::kConcurrent);
      timings.push_back(
          TimeBackend("emulation concurrent", concurrent, request, reference, args.repeats));
    }
    for (int t : args.threads) {
      fdm::EmulationBackend parallel(fdm::EmulationMode::kParallel, t);
      timings.push_back(TimeBackend("emulation parallel x" + std::to_string(t), parallel, request,
                                    reference, args.repeats));
    }
    if (args.device_model) {
      fdm::BackendOptions o;
      o.backend = "device-model";
      std::shared_ptr<fdm::MapUpdateBackend> dm = fdm::CreateBackend(o);
      timings.push_back(TimeBackend("device model", *dm, request, reference, args.repeats));
    }

    // 4. Report.
    std::ostringstream md;
    char line[256];
    std::snprintf(line, sizeof line,
                  "Map update %d of `%s`: %ux%u, %u points scanned, "
                  "%u scan steps, %u valid points after the update.\n\n",
                  args.frame, args.dataset.c_str(), request.params.width, request.params.height,
                  ref.stats.points_scanned, ref.stats.scan_steps, ref.stats.valid_points);
    md << line;
    md << "| backend | median ms | min ms | vs dataflow | output identical |\n";
    md << "|---|---:|---:|---:|---|\n";
    const double base = timings.front().median_ms;
    for (const Timing& t : timings) {
      std::snprintf(line, sizeof line, "| %s | %.1f | %.1f | %.2fx | %s |\n", t.name.c_str(),
                    t.median_ms, t.min_ms, base / t.median_ms, t.identical ? "yes" : "NO");
      md << line;
    }
    std::snprintf(line, sizeof line,
                  "| cycle simulation, 100 MHz, N=5 (ideal %.2f ms; stalls: scan %.2f, FIFO "
                  "full %.2f, memory %.2f ms) | %.2f | | %.2fx | (model) |\n",
                  model.ideal_cycles() / 1e5, model.scan_bound_cycles / 1e5,
                  model.fifo_full_cycles / 1e5, model.memory_bound_cycles / 1e5, model.total_ms,
                  base / model.total_ms);
    md << line;
    std::cout << md.str();
    if (!args.markdown.empty()) {
      std::ofstream f(args.markdown);
      f << md.str();
      if (!f) throw std::runtime_error("cannot write " + args.markdown);
    }
    for (const Timing& t : timings) {
      if (!t.identical) {
        std::cerr << "error: " << t.name << " output differs from the dataflow emulation\n";
        return fdm::cli::kRuntimeError;
      }
    }
    return fdm::cli::kOk;
  });
}
