// Copyright (c) 2026, fpga_depth_mapper authors. BSD-3-Clause.
//
// record_ranges: the dynamic ranges of the kernel's intermediate quantities
// on a sequence, for choosing fixed-point word lengths (hw/README.md,
// "Fixed-point datapath"). The mapper runs the sequence with the emulation;
// every map update is also observed point by point through the kernel's
// per-point path (ObserveRows with an ObserveProbe, hw/kernel/observe_point.h)
// and each quantity's range is recorded: inverse depth and variance, image
// gradients, the epipolar segment's coordinates and steps, the 5-point
// pattern, the SSD sums and residual dot products, the EKF gain.
//
//   record_ranges --dataset DIR [--frames N] [--datapath float|fixed] [--markdown FILE]
//
// Prints one Markdown table: per quantity the count, min, max, the 1st and
// 99th percentile of |v| (from a histogram of log2|v| in 1/8 octaves), the
// integer bits max|v| needs (sign included) and the bits a plain fixed point
// needs to hold p1(|v|) to 1 % (7 fraction bits below its leading bit).
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "cli.h"
#include "fpga_depth_mapper/dataset.h"
#include "fpga_depth_mapper/depth_mapper.h"
#include "fpga_depth_mapper/emulation_backend.h"
#include "fpga_depth_mapper/param_domain.h"
#include "hw/kernel/derived_params.h"
#include "hw/kernel/map_filters.h"
#include "hw/kernel/observe_point.h"

namespace {

// One quantity's range: extremes and a histogram of log2|v| (1/8 octave
// bins from 2^-64 to 2^64; zeros counted apart).
class Range {
 public:
  static constexpr int kBinsPerOctave = 8;
  static constexpr int kMinExp = -64;
  static constexpr int kBins = 128 * kBinsPerOctave;

  explicit Range(std::string name) : name_(std::move(name)), hist_(kBins, 0) {}
  void Add(float v) {
    if (!std::isfinite(v)) {
      ++non_finite_;
      return;
    }
    ++count_;
    min_ = std::min(min_, static_cast<double>(v));
    max_ = std::max(max_, static_cast<double>(v));
    const double a = std::fabs(static_cast<double>(v));
    if (a == 0.0) {
      ++zeros_;
      return;
    }
    int bin = static_cast<int>(std::floor((std::log2(a) - kMinExp) * kBinsPerOctave));
    bin = bin < 0 ? 0 : (bin >= kBins ? kBins - 1 : bin);
    ++hist_[bin];
  }
  // The q-quantile of |v| over the non-zero values (upper edge of its bin).
  double AbsQuantile(double q) const {
    const int64_t nonzero = count_ - zeros_;
    if (nonzero <= 0) return 0.0;
    const int64_t target = static_cast<int64_t>(std::ceil(q * static_cast<double>(nonzero)));
    int64_t seen = 0;
    for (int b = 0; b < kBins; ++b) {
      seen += hist_[b];
      if (seen >= target && seen > 0) {
        return std::exp2(kMinExp + static_cast<double>(b + 1) / kBinsPerOctave);
      }
    }
    return std::exp2(kMinExp + 128.0);
  }
  std::string Row() const {
    char line[512];
    if (count_ == 0) {
      std::snprintf(line, sizeof line, "| %s | 0 | | | | | | |\n", name_.c_str());
      return line;
    }
    const double max_abs = std::max(std::fabs(min_), std::fabs(max_));
    const int sign = min_ < 0 ? 1 : 0;
    const int int_bits = max_abs >= 1.0 ? static_cast<int>(std::floor(std::log2(max_abs))) + 1 : 0;
    const double p1 = AbsQuantile(0.01);
    const int frac_bits = p1 > 0 ? static_cast<int>(std::ceil(-std::log2(p1))) + 7 : 0;
    std::snprintf(line, sizeof line, "| %s | %lld | %.4g | %.4g | %.3g | %.3g | %d | %d |\n",
                  name_.c_str(), static_cast<long long>(count_), min_, max_, p1, AbsQuantile(0.99),
                  int_bits + sign, int_bits + sign + std::max(0, frac_bits));
    return line;
  }

 private:
  std::string name_;
  int64_t count_ = 0, zeros_ = 0, non_finite_ = 0;
  double min_ = std::numeric_limits<double>::infinity();
  double max_ = -std::numeric_limits<double>::infinity();
  std::vector<int64_t> hist_;
};

enum Quantity {
  kMaxGrad,
  kKfGrad,
  kEplDir,
  kPosition,
  kStep,
  kEplLength,
  kRescale,
  kPattern,
  kSsd,
  kDot,
  kStereoIdepth,
  kStereoVar,
  kPriorIdepth,
  kPriorVar,
  kMapIdepth,
  kMapVar,
  kEkfGain,
  kCount
};

class RangeProbe : public fdm::ObserveProbe {
 public:
  explicit RangeProbe(float succ_var_inc_fac) : succ_(succ_var_inc_fac) {
    const char* names[kCount] = {"max gradient (3x3)",
                                 "keyframe gradient gx, gy (half central difference)",
                                 "epipolar direction epxn, epyn",
                                 "segment coordinates p_far, p_close (px)",
                                 "scan step inc (px)",
                                 "epipolar length (px)",
                                 "rescale factor",
                                 "5-point pattern real_val",
                                 "SSD best / second / pre / post",
                                 "residual dot products",
                                 "stereo inverse depth",
                                 "stereo variance",
                                 "prior inverse depth (smoothed)",
                                 "prior variance (smoothed)",
                                 "map inverse depth",
                                 "map variance",
                                 "EKF gain w = var_obs / (var_obs + var_prior)"};
    for (const char* n : names) ranges_.emplace_back(n);
  }
  void Observed(const fdm::ObservedQuantities& q) override {
    ranges_[kMaxGrad].Add(q.checked->max_grad);
    const fdm::EplPoint& e = *q.epl;
    if (q.checked->action == fdm::PointAction::kUpdate) {
      ranges_[kPriorIdepth].Add(q.before->idepth_smoothed);
      ranges_[kPriorVar].Add(q.before->idepth_var_smoothed);
    }
    if (e.scan) {
      const fdm::ScanSetup& s = e.setup;
      ranges_[kKfGrad].Add(s.kf_gx);
      ranges_[kKfGrad].Add(s.kf_gy);
      ranges_[kEplDir].Add(s.epxn);
      ranges_[kEplDir].Add(s.epyn);
      for (int a = 0; a < 2; ++a) {
        ranges_[kPosition].Add(s.p_far[a]);
        ranges_[kPosition].Add(s.p_close[a]);
        ranges_[kStep].Add(s.inc[a]);
      }
      ranges_[kEplLength].Add(s.epl_length);
      ranges_[kRescale].Add(s.rescale_factor);
      for (float v : s.real_val) ranges_[kPattern].Add(v);
    }
    if (q.lpu != nullptr) {
      ranges_[kSsd].Add(q.lpu->best_err);
      ranges_[kSsd].Add(q.lpu->second_err);
      if (q.lpu->best_err_pre >= 0.0f) ranges_[kSsd].Add(q.lpu->best_err_pre);
      if (q.lpu->best_err_post >= 0.0f) ranges_[kSsd].Add(q.lpu->best_err_post);
      ranges_[kDot].Add(q.lpu->best_diff_err_pre);
      ranges_[kDot].Add(q.lpu->best_diff_err_post);
    }
    if (q.stereo->status == fdm::StereoStatus::kOk && q.lpu != nullptr) {
      ranges_[kStereoIdepth].Add(q.stereo->idepth);
      ranges_[kStereoVar].Add(q.stereo->var);
    }
    if (q.after->outcome == static_cast<uint8_t>(fdm::PointOutcome::kUpdated)) {
      // Depth Integration's gain (depth_integration.cpp).
      const float id_var = q.before->idepth_var * succ_;
      ranges_[kEkfGain].Add(q.stereo->var / (q.stereo->var + id_var));
    }
    if (q.after->valid()) {
      ranges_[kMapIdepth].Add(q.after->idepth);
      ranges_[kMapVar].Add(q.after->idepth_var);
    }
  }
  std::string Table() const {
    std::string t =
        "| quantity | count | min | max | p1 abs | p99 abs | integer bits | plain fixed bits "
        "(p1 to 1 %) |\n|---|---:|---:|---:|---:|---:|---:|---:|\n";
    for (const Range& r : ranges_) t += r.Row();
    return t;
  }

 private:
  float succ_;
  std::vector<Range> ranges_;
};

// Forwards every update to the emulation after observing it point by point
// with the probe (the same per-point path, so the same quantities).
class ObservingBackend : public fdm::MapUpdateBackend {
 public:
  ObservingBackend(std::shared_ptr<fdm::MapUpdateBackend> inner, RangeProbe* probe)
      : inner_(std::move(inner)), probe_(probe) {}
  std::string Name() const override { return inner_->Name(); }
  fdm::ImageSizeLimit size_limit() const override { return inner_->size_limit(); }
  fdm::MapUpdateResult Update(const fdm::MapUpdateRequest& request,
                              fdm::MapPoint* map_out) override {
    const int width = static_cast<int>(request.params->width);
    const int height = static_cast<int>(request.params->height);
    const size_t n = static_cast<size_t>(width) * height;
    max_grad_.resize(n);
    observed_.resize(n);
    fdm::ComputeMaxGradients(request.keyframe_image, width, height, max_grad_.data());
    fdm::ObserveInputs in;
    in.params = request.params;
    in.derived = fdm::ComputeDerivedParams(*request.params);
    in.keyframe_image = request.keyframe_image;
    in.frame_image = request.frame_image;
    in.max_grad = max_grad_.data();
    in.probe = probe_;
    uint32_t steps = 0;
    fdm::ObserveRows(in, request.map_in, observed_.data(), 0, height, &steps);
    ++updates_;
    return inner_->Update(request, map_out);
  }
  int updates() const { return updates_; }

 private:
  std::shared_ptr<fdm::MapUpdateBackend> inner_;
  RangeProbe* probe_;
  std::vector<float> max_grad_;
  std::vector<fdm::MapPoint> observed_;
  int updates_ = 0;
};

}  // namespace

int main(int argc, char** argv) {
  std::string dataset_dir, markdown;
  long frames = -1;
  fdm::Datapath datapath = fdm::Datapath::kFloat;
  auto app = fdm::cli::MakeApp(
      "record_ranges",
      "Maps a TUM-layout sequence with the emulation and records the dynamic range of every "
      "intermediate quantity of the kernel's observe step (fixed-point word lengths).");
  app->add_option("--dataset", dataset_dir, "TUM-layout dataset")->required()->type_name("DIR");
  app->add_option("--frames", frames, "process at most N frames (default all)")
      ->type_name("N")
      ->check(fdm::cli::kPositive);
  fdm::cli::AddParsed(*app, "--datapath", &datapath, fdm::ParseDatapath,
                      "the kernel's arithmetic while recording", "float")
      ->type_name("float|fixed");
  app->add_option("--markdown", markdown, "also write the table to FILE")->type_name("FILE");
  return fdm::cli::Main(*app, argc, argv, [&] {
    const fdm::TumDataset dataset(dataset_dir);
    fdm::MappingOptions options;
    fdm::SetDatapath(datapath, &options.params);
    RangeProbe probe(options.params.succ_var_inc_fac);
    auto backend = std::make_shared<ObservingBackend>(
        std::make_shared<fdm::EmulationBackend>(fdm::EmulationMode::kParallel, 0), &probe);
    fdm::DepthMapper mapper(dataset.camera(), options, backend);
    const long n = frames > 0 ? std::min<long>(frames, static_cast<long>(dataset.size()))
                              : static_cast<long>(dataset.size());
    for (long i = 0; i < n; ++i) {
      fdm::Frame f;
      f.timestamp = dataset.frames()[i].timestamp;
      f.image = dataset.LoadImage(static_cast<int>(i));
      f.camera_to_world = dataset.frames()[i].camera_to_world;
      mapper.ProcessFrame(f);
      std::fprintf(stderr, "\rrecord_ranges: frame %ld/%ld", i + 1, n);
    }
    std::fprintf(stderr, "\n");
    char head[512];
    std::snprintf(head, sizeof head, "Ranges on `%s`: %ld frames, %d map updates, %s datapath.\n\n",
                  dataset_dir.c_str(), n, backend->updates(), fdm::DatapathName(datapath));
    const std::string out = std::string(head) + probe.Table();
    std::cout << out;
    if (!markdown.empty()) {
      std::ofstream f(markdown);
      f << out;
      if (!f) throw std::runtime_error("cannot write " + markdown);
    }
    return fdm::cli::kOk;
  });
}
