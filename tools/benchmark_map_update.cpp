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
//
// With --sequence it times every map update of the sequence instead: the
// mapper runs the whole dataset once; each update's request goes to every
// configuration in turn (parallel at each thread count; dataflow and
// concurrent on every --slow-every-th update, at the design point's sizes
// only; with --counters also parallel with the per-point workload counters
// on), each output is compared byte for byte with the first configuration's,
// and the table gives median, p95, p99 and max per update plus the keyframe
// creation times (finalize + propagation + filters) of the mapper.
//
//   benchmark_map_update --sequence --dataset DIR [--frames N] [--threads-list 1,2,4]
//       [--modes parallel,dataflow,concurrent] [--slow-every K=10] [--counters]
//       [--label NAME] [--markdown FILE] [--datapath float|fixed]


#include <algorithm>
#include <cmath>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <iostream>
#include <memory>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "cli.h"
#include "fpga_depth_mapper/atomic_file.h"
#include "fpga_depth_mapper/backend_factory.h"
#include "fpga_depth_mapper/cycle_simulation.h"
#include "fpga_depth_mapper/dataset.h"
#include "fpga_depth_mapper/depth_mapper.h"
#include "fpga_depth_mapper/emulation_backend.h"
#include "fpga_depth_mapper/param_domain.h"
#include "fpga_depth_mapper/scan_workload.h"
#include "hw/kernel/kernel_config.h"

namespace {

/// The result table on stdout and, if `file` is given, in `file`, written
/// atomically (a failed write leaves no partial table; FileWriteError).
void PrintTable(const std::string& markdown, const std::string& file) {
  std::cout << markdown;
  if (!file.empty()) fdm::WriteFileAtomically(file, markdown);
}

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
  // --sequence
  bool sequence = false;
  int frames = 0;  // 0 = all
  std::vector<std::string> modes = {"parallel", "dataflow", "concurrent"};
  int slow_every = 10;
  bool counters = false;
  std::string label;
  std::string per_update;  // --sequence: CSV of every update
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
  app.add_flag("--sequence", a->sequence,
               "time every map update of the sequence instead of one (median, p95, p99, max; "
               "keyframe creation times)");
  app.add_option("--frames", a->frames, "--sequence: the first N frames (default all)")
      ->type_name("N")
      ->check(CLI::Range(1, 1 << 30));
  app.add_option("--modes", a->modes,
                 "--sequence: emulation modes; dataflow and concurrent run every K-th update and "
                 "only at sizes up to the design point")
      ->type_name("parallel,dataflow,concurrent")
      ->delimiter(',')
      ->multi_option_policy(CLI::MultiOptionPolicy::TakeAll)
      ->allow_extra_args(false)
      ->check(CLI::IsMember({"parallel", "dataflow", "concurrent"}));
  app.add_option("--slow-every", a->slow_every,
                 "--sequence: dataflow and concurrent time every K-th update")
      ->type_name("K")
      ->check(CLI::Range(1, 1 << 30));
  app.add_flag("--counters", a->counters,
               "--sequence: also time parallel with the per-point workload counters on (at the "
               "second thread count, or the first)");
  app.add_option("--label", a->label, "--sequence: the size column (default WxH)")
      ->type_name("NAME");
  app.add_option("--per-update", a->per_update,
                 "--sequence: every update as a CSV row (its keyframe, its number on that "
                 "keyframe, scanned points, scan steps, points created and updated, the time "
                 "of each configuration), to find the outliers")
      ->type_name("FILE.csv");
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

// ---- --sequence ----

// Nearest-rank percentile (q in (0, 1]) of a non-empty sample.
double Percentile(std::vector<double> v, double q) {
  std::sort(v.begin(), v.end());
  size_t rank = static_cast<size_t>(std::ceil(q * static_cast<double>(v.size())));
  rank = std::max<size_t>(1, std::min(rank, v.size()));
  return v[rank - 1];
}

// One timed configuration of the sequence benchmark.
struct SequenceConfig {
  std::string mode;  // parallel / dataflow / concurrent
  int threads = 0;   // parallel only
  bool counters = false;
  bool slow = false;  // timed on every slow_every-th update only
  std::unique_ptr<fdm::EmulationBackend> backend;
  std::vector<double> ms;
  bool identical = true;
  std::string Name() const {
    std::string n = mode;
    if (mode == "parallel") n += " x" + std::to_string(threads);
    if (counters) n += ", workload counters on";
    return n;
  }
};

// The mapper's backend: runs each request on every configuration (the first
// one's output goes back to the mapper) and keeps the update times.
class SequenceBackend : public fdm::MapUpdateBackend {
 public:
  SequenceBackend(std::vector<SequenceConfig>* configs, int slow_every)
      : configs_(configs), slow_every_(slow_every) {}
  std::string Name() const override { return configs_->front().backend->Name(); }
  fdm::ImageSizeLimit size_limit() const override { return fdm::ImageSizeLimit::kSoftware; }
  fdm::MapUpdateResult Update(const fdm::MapUpdateRequest& request,
                              fdm::MapPoint* map_out) override {
    const size_t n = static_cast<size_t>(request.params->width) * request.params->height;
    const bool slow_turn = (updates_ % slow_every_) == slow_every_ / 2;
    std::vector<size_t> times;  // each configuration's updates timed before this one
    for (const SequenceConfig& c : *configs_) times.push_back(c.ms.size());
    fdm::MapUpdateResult first;
    for (size_t c = 0; c < configs_->size(); ++c) {
      SequenceConfig& cfg = (*configs_)[c];
      if (cfg.slow && !slow_turn) continue;
      fdm::MapPoint* out = map_out;
      if (c > 0) {
        scratch_.resize(n);
        std::memset(static_cast<void*>(scratch_.data()), 0xA5, n * sizeof(fdm::MapPoint));
        out = scratch_.data();
      }
      const fdm::MapUpdateResult r = cfg.backend->Update(request, out);
      cfg.ms.push_back(r.wall_ms);
      if (c == 0) {
        first = r;
        const fdm::UpdateStats& st = r.stats;
        char row[200];
        std::snprintf(row, sizeof row, "%d,%d,%u,%u,%u,%u", updates_ + 1,
                      static_cast<int>(request.params->num_mapped_on_keyframe), st.points_scanned,
                      st.scan_steps,
                      st.outcome_counts[static_cast<int>(fdm::PointOutcome::kCreated)],
                      st.outcome_counts[static_cast<int>(fdm::PointOutcome::kUpdated)]);
        rows_.push_back(row);
      } else if (std::memcmp(out, map_out, n * sizeof(fdm::MapPoint)) != 0) {
        cfg.identical = false;
      }
    }
    for (size_t c = 0; c < configs_->size(); ++c) {
      const SequenceConfig& cfg = (*configs_)[c];
      char ms[32];
      std::snprintf(ms, sizeof ms, ",%.2f", cfg.ms.size() > times[c] ? cfg.ms.back() : 0.0);
      rows_.back() += ms;
    }
    ++updates_;
    std::fprintf(stderr, "\r  update %d", updates_);
    return first;
  }

  /// --per-update: a header, then one row per update (times 0 where a
  /// configuration skipped the update).
  std::string Csv() const {
    std::string csv = "update,update_on_keyframe,points_scanned,scan_steps,created,updated";
    for (const SequenceConfig& c : *configs_) csv += ",ms " + c.Name();
    csv += "\n";
    for (const std::string& r : rows_) csv += r + "\n";
    return csv;
  }

 private:
  std::vector<SequenceConfig>* configs_;
  int slow_every_;
  int updates_ = 0;
  std::vector<fdm::MapPoint> scratch_;
  std::vector<std::string> rows_;
};

fdm::cli::ExitCode RunSequence(const Args& args) {
  fdm::TumDataset dataset(args.dataset);
  const fdm::PinholeCamera& camera = dataset.camera();
  const bool fits_design_point =
      fdm::ImageSizeProblem(camera.width, camera.height, fdm::ImageSizeLimit::kDesignPoint).empty();
  std::vector<SequenceConfig> configs;
  auto add = [&](const std::string& mode, int threads, bool counters) {
    SequenceConfig c;
    c.mode = mode;
    c.threads = threads;
    c.counters = counters;
    c.slow = mode != "parallel";
    c.backend.reset(new fdm::EmulationBackend(fdm::ParseEmulationMode(mode), threads));
    // Update times only: the cycle simulation runs after the timed part and
    // is switched off (with it the parallel mode's workload counters), except
    // for the configuration that measures the counters.
    c.backend->set_model_hardware(counters);
    // The counters' configuration hands its workload out (as the node does)
    // instead of simulating it here: the simulation (~3x an update's
    // instructions) would only evict the caches before the next update.
    if (counters) c.backend->set_defer_hardware_model(true);
    configs.push_back(std::move(c));
  };
  const bool parallel = std::find(args.modes.begin(), args.modes.end(), "parallel") !=
                        args.modes.end();
  if (parallel) {
    for (int t : args.threads) add("parallel", t, false);
    if (args.counters) add("parallel", args.threads.size() > 1 ? args.threads[1] : args.threads[0],
                           true);
  }
  for (const std::string& m : args.modes) {
    if (m == "parallel") continue;
    if (!fits_design_point) {
      std::fprintf(stderr, "%s skipped: %dx%d exceeds the design point\n", m.c_str(),
                   camera.width, camera.height);
      continue;
    }
    add(m, 1, false);
  }
  if (configs.empty() || configs.front().slow) {
    throw std::runtime_error("--sequence needs the parallel mode (it drives the mapper)");
  }

  auto backend = std::make_shared<SequenceBackend>(&configs, args.slow_every);
  fdm::MappingOptions mapping;
  fdm::SetDatapath(args.datapath, &mapping.params);
  // Keyframe creation's filters on the second thread count of the list (2 by
  // default), as offline_mapper and the node run them on ~threads.
  mapping.threads = args.threads.size() > 1 ? args.threads[1] : args.threads[0];
  fdm::DepthMapper mapper(camera, mapping, backend);
  std::vector<double> keyframe_ms;
  int n = static_cast<int>(dataset.size());
  if (args.frames > 0) n = std::min(n, args.frames);
  for (int i = 0; i < n; ++i) {
    fdm::Frame f;
    f.timestamp = dataset.frames()[i].timestamp;
    f.image = dataset.LoadImage(i);
    f.camera_to_world = dataset.frames()[i].camera_to_world;
    const fdm::FrameResult r = mapper.ProcessFrame(f);
    // The first frame's keyframe is initialized, not created from another.
    if (r.new_keyframe && i > 0) keyframe_ms.push_back(r.keyframe_ms);
  }
  std::fprintf(stderr, "\n");

  const std::string label = args.label.empty()
                                ? std::to_string(camera.width) + "x" + std::to_string(camera.height)
                                : args.label;
  std::ostringstream md;
  char line[320];
  md << "| size | configuration | updates | median ms | p95 ms | p99 ms | max ms | output identical |\n";
  md << "|---|---|---:|---:|---:|---:|---:|---|\n";
  bool all_identical = true;
  for (const SequenceConfig& c : configs) {
    if (c.ms.empty()) continue;
    std::snprintf(line, sizeof line, "| %s | %s | %zu | %.1f | %.1f | %.1f | %.1f | %s |\n",
                  label.c_str(), c.Name().c_str(), c.ms.size(), Percentile(c.ms, 0.5),
                  Percentile(c.ms, 0.95), Percentile(c.ms, 0.99),
                  *std::max_element(c.ms.begin(), c.ms.end()),
                  &c == &configs.front() ? "(reference)" : (c.identical ? "yes" : "NO"));
    md << line;
    all_identical = all_identical && c.identical;
  }
  md << "\n";
  // Paired ratios: each update is timed on every parallel configuration one
  // after the other, so the ratio of an update's two times is less exposed to
  // the machine's drift than the ratio of two medians.
  auto paired = [&](const SequenceConfig& a, const SequenceConfig& b) {
    std::vector<double> r;
    for (size_t i = 0; i < std::min(a.ms.size(), b.ms.size()); ++i) {
      if (b.ms[i] > 0) r.push_back(a.ms[i] / b.ms[i]);
    }
    return r.empty() ? 0.0 : Percentile(r, 0.5);
  };
  const SequenceConfig* one_thread = nullptr;
  for (const SequenceConfig& c : configs) {
    if (c.mode == "parallel" && c.threads == 1 && !c.counters) one_thread = &c;
  }
  for (const SequenceConfig& c : configs) {
    if (c.slow || c.ms.empty()) continue;
    if (c.counters) {
      for (const SequenceConfig& base : configs) {
        if (base.mode == c.mode && base.threads == c.threads && !base.counters) {
          std::snprintf(line, sizeof line,
                        "Workload counters (%s, paired per update, median of %zu): %s / %s = "
                        "%.3f (%+.1f %%).\n",
                        label.c_str(), c.ms.size(), c.Name().c_str(), base.Name().c_str(),
                        paired(c, base), 100.0 * (paired(c, base) - 1.0));
          md << line;
        }
      }
    } else if (one_thread != nullptr && &c != one_thread) {
      std::snprintf(line, sizeof line,
                    "Thread scaling (%s, paired per update, median of %zu): %s / %s = %.2fx "
                    "(ratio of the medians %.2fx).\n",
                    label.c_str(), c.ms.size(), one_thread->Name().c_str(), c.Name().c_str(),
                    paired(*one_thread, c), Percentile(one_thread->ms, 0.5) / Percentile(c.ms, 0.5));
      md << line;
    }
  }
  md << "\n";
  if (keyframe_ms.empty()) {
    md << "Keyframe creation (" << label << "): no keyframe was created after the first.\n";
  } else {
    std::snprintf(line, sizeof line,
                  "Keyframe creation (%s, finalize + propagation + filters, %d threads): %zu "
                  "keyframes, median %.1f ms, p95 %.1f ms, p99 %.1f ms, max %.1f ms.\n",
                  label.c_str(), mapping.threads, keyframe_ms.size(), Percentile(keyframe_ms, 0.5),
                  Percentile(keyframe_ms, 0.95), Percentile(keyframe_ms, 0.99),
                  *std::max_element(keyframe_ms.begin(), keyframe_ms.end()));
    md << line;
  }
  PrintTable(md.str(), args.markdown);
  if (!args.per_update.empty()) fdm::WriteFileAtomically(args.per_update, backend->Csv());
  if (!all_identical) {
    std::cerr << "error: an output differs from the reference configuration's\n";
    return fdm::cli::kRuntimeError;
  }
  return fdm::cli::kOk;
}

}  // namespace

int main(int argc, char** argv) {
  Args args;
  auto app = fdm::cli::MakeApp(
      "benchmark_map_update",
      "Runs the mapper on DIR (TUM layout) with the emulation until its N-th map update, records "
      "that update and times it R times on the dataflow emulation, the concurrent emulation (one "
      "thread per dataflow process, bounded FIFOs), the parallel emulation at each thread count "
      "and the device model; checks that all outputs are byte-identical. With --sequence it times "
      "every map update of the sequence on each configuration instead (parallel per thread count; "
      "dataflow and concurrent every K-th update) and prints median, p95, p99 and max per update "
      "and the keyframe creation times.");
  AddFlags(*app, &args);
  return fdm::cli::Main(*app, argc, argv, [&] {
    if (args.sequence) return RunSequence(args);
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
        fdm::CycleSimConfig{}, fdm::RecordScanWorkload(request.View(), 2),
        fdm::DescribeKernel(fdm::kMaxWidth, fdm::kMaxHeight, args.datapath));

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
      o.datapath = args.datapath;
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
    PrintTable(md.str(), args.markdown);
    for (const Timing& t : timings) {
      if (!t.identical) {
        std::cerr << "error: " << t.name << " output differs from the dataflow emulation\n";
        return fdm::cli::kRuntimeError;
      }
    }
    return fdm::cli::kOk;
  });
}
