// Copyright (c) 2026, fpga_depth_mapper authors. BSD-3-Clause.
#include "lib/depth_evaluation.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <limits>
#include <memory>
#include <sstream>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "fpga_depth_mapper/dataset.h"

namespace fdm {

namespace fs = std::filesystem;

namespace {

[[noreturn]] void Fail(const std::string& where, const std::string& what) {
  throw EvaluationError(where + ": " + what);
}

std::string SizeText(const cv::Mat& m) {
  return std::to_string(m.cols) + "x" + std::to_string(m.rows);
}

void CheckPair(const cv::Mat& est_m, const cv::Mat& gt_m) {
  if (est_m.type() != CV_32FC1 || gt_m.type() != CV_32FC1) {
    Fail("EvaluateDepth", "depth maps must be CV_32FC1 metres, got types " +
                              std::to_string(est_m.type()) + " (estimate) and " +
                              std::to_string(gt_m.type()) + " (ground truth)");
  }
  if (est_m.size() != gt_m.size()) {
    Fail("EvaluateDepth",
         "estimate is " + SizeText(est_m) + " but ground truth is " + SizeText(gt_m));
  }
}

std::string Fixed(double v, int digits) {
  std::ostringstream s;
  s << std::fixed << std::setprecision(digits) << v;
  return s.str();
}

}  // namespace

// ---- statistics ----------------------------------------------------------

cv::Mat RelativeErrorMap(const cv::Mat& est_m, const cv::Mat& gt_m) {
  CheckPair(est_m, gt_m);
  cv::Mat err(gt_m.size(), CV_32FC1, cv::Scalar(std::numeric_limits<float>::quiet_NaN()));
  for (int y = 0; y < gt_m.rows; ++y) {
    const float* e = est_m.ptr<float>(y);
    const float* g = gt_m.ptr<float>(y);
    float* out = err.ptr<float>(y);
    for (int x = 0; x < gt_m.cols; ++x) {
      if (IsValidDepth(e[x]) && IsValidDepth(g[x])) {
        out[x] = static_cast<float>(std::abs(static_cast<double>(e[x]) - g[x]) / g[x]);
      }
    }
  }
  return err;
}

void DepthErrorAccumulator::Add(const cv::Mat& est_m, const cv::Mat& gt_m) {
  CheckPair(est_m, gt_m);
  total_ += static_cast<int64_t>(gt_m.total());
  for (int y = 0; y < gt_m.rows; ++y) {
    const float* e = est_m.ptr<float>(y);
    const float* g = gt_m.ptr<float>(y);
    for (int x = 0; x < gt_m.cols; ++x) {
      const bool ev = IsValidDepth(e[x]), gv = IsValidDepth(g[x]);
      estimated_ += ev;
      gt_ += gv;
      if (ev && gv) {
        errors_.push_back(static_cast<float>(std::abs(static_cast<double>(e[x]) - g[x]) / g[x]));
      }
    }
  }
}

void DepthErrorAccumulator::Merge(const DepthErrorAccumulator& other) {
  total_ += other.total_;
  estimated_ += other.estimated_;
  gt_ += other.gt_;
  errors_.insert(errors_.end(), other.errors_.begin(), other.errors_.end());
}

DepthErrorStats DepthErrorAccumulator::Stats() const {
  DepthErrorStats s;
  s.total_pixels = total_;
  s.estimated_pixels = estimated_;
  s.gt_pixels = gt_;
  s.points = static_cast<int64_t>(errors_.size());
  s.density = total_ > 0 ? static_cast<double>(estimated_) / static_cast<double>(total_) : 0.0;
  if (errors_.empty()) {
    // No point to score: the errors are unknown, not zero.
    const double nan = std::numeric_limits<double>::quiet_NaN();
    s.median_rel_error = s.mean_rel_error = s.within5 = s.within10 = nan;
    return s;
  }
  double sum = 0;
  int64_t in5 = 0, in10 = 0;
  for (float e : errors_) {
    sum += e;
    in5 += e <= 0.05f;
    in10 += e <= 0.10f;
  }
  const double n = static_cast<double>(errors_.size());
  s.mean_rel_error = sum / n;
  s.within5 = static_cast<double>(in5) / n;
  s.within10 = static_cast<double>(in10) / n;
  // Exact median; for an even count the mean of the two middle values.
  std::vector<float> v(errors_);
  const size_t mid = v.size() / 2;
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(mid), v.end());
  double median = v[mid];
  if (v.size() % 2 == 0) {
    const float lower = *std::max_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(mid));
    median = 0.5 * (median + lower);
  }
  s.median_rel_error = median;
  return s;
}

DepthErrorStats EvaluateDepth(const cv::Mat& est_m, const cv::Mat& gt_m) {
  DepthErrorAccumulator acc;
  acc.Add(est_m, gt_m);
  return acc.Stats();
}

// ---- keyframes.txt -------------------------------------------------------

std::vector<KeyframeEntry> ReadKeyframeList(const std::string& file) {
  std::ifstream in(file);
  if (!in) Fail(file, "cannot open (expected the offline_mapper's keyframes.txt)");
  std::vector<KeyframeEntry> list;
  std::string text;
  int number = 0;
  while (std::getline(in, text)) {
    ++number;
    const std::string where = file + ":" + std::to_string(number);
    const size_t hash = text.find('#');
    if (hash != std::string::npos) text.resize(hash);
    std::istringstream tokens(text);
    std::vector<std::string> t;
    for (std::string s; tokens >> s;) t.push_back(s);
    if (t.empty()) continue;
    if (t.size() != 9) {
      Fail(where, "expected 9 fields 'timestamp depth/<ts>.png tx ty tz qx qy qz qw', found " +
                      std::to_string(t.size()));
    }
    double v[9] = {0};
    static const char* kNames[9] = {"timestamp", "", "tx", "ty", "tz", "qx", "qy", "qz", "qw"};
    for (int i = 0; i < 9; ++i) {
      if (i == 1) continue;
      size_t used = 0;
      try {
        v[i] = std::stod(t[i], &used);
      } catch (const std::exception&) {
        used = 0;
      }
      if (used != t[i].size() || !std::isfinite(v[i])) {
        Fail(where, std::string("bad ") + kNames[i] + " '" + t[i] + "'");
      }
    }
    KeyframeEntry k;
    k.timestamp = v[0];
    k.depth_path = t[1];
    try {
      k.camera_to_world = PoseFromTranslationQuaternion(v[2], v[3], v[4], v[5], v[6], v[7], v[8]);
    } catch (const std::invalid_argument& e) {
      Fail(where, e.what());
    }
    if (!list.empty() && !(k.timestamp > list.back().timestamp)) {
      Fail(where, "timestamps must increase: " + FormatTimestamp(k.timestamp) + " after " +
                      FormatTimestamp(list.back().timestamp));
    }
    list.push_back(std::move(k));
  }
  if (in.bad()) Fail(file, "read error");
  return list;
}

// ---- result folder -------------------------------------------------------

namespace {

std::string Join(const std::string& folder, const std::string& path) {
  const fs::path p(path);
  return p.is_absolute() ? p.string() : (fs::path(folder) / p).lexically_normal().string();
}

/// Index of the entry nearest to t, or -1 if none within tol.
long NearestWithin(const std::vector<TimedPath>& list, double t, double tol) {
  long best = -1;
  double best_dt = tol;
  auto it = std::lower_bound(list.begin(), list.end(), t,
                             [](const TimedPath& a, double x) { return a.timestamp < x; });
  for (auto c : {it - 1, it}) {
    if (c < list.begin() || c >= list.end()) continue;
    const double dt = std::abs(c->timestamp - t);
    if (dt <= best_dt) {
      best_dt = dt;
      best = static_cast<long>(c - list.begin());
    }
  }
  return best;
}

void CheckSameCamera(const PinholeCamera& result, const std::string& result_file,
                     const PinholeCamera& dataset, const std::string& dataset_file) {
  if (result.HasDistortion()) {
    Fail(result_file, "the result camera must be an undistorted pinhole (zero distortion)");
  }
  const PinholeCamera d = dataset.Undistorted();
  auto differs = [](double a, double b) {
    return std::abs(a - b) > 1e-6 * std::max(1.0, std::abs(b));
  };
  if (result.width != d.width || result.height != d.height || differs(result.fx, d.fx) ||
      differs(result.fy, d.fy) || differs(result.cx, d.cx) || differs(result.cy, d.cy)) {
    Fail(result_file, "camera " + result.ToString() + " differs from the dataset's " +
                          dataset_file + " (undistorted: " + d.ToString() +
                          "); depth maps cannot be compared pixel by pixel");
  }
}

void CheckMapSize(const cv::Mat& m, const PinholeCamera& c, const std::string& file,
                  const std::string& camera_file) {
  if (m.cols != c.width || m.rows != c.height) {
    Fail(file, "depth map is " + SizeText(m) + " but " + camera_file + " says " +
                   std::to_string(c.width) + "x" + std::to_string(c.height));
  }
}

}  // namespace

ResultEvaluation EvaluateResultFolder(const std::string& result_dir, const std::string& dataset_dir,
                                      const EvaluationOptions& options) {
  if (!fs::is_directory(result_dir)) Fail(result_dir, "result folder does not exist");
  if (!fs::is_directory(dataset_dir)) Fail(dataset_dir, "dataset folder does not exist");
  if (!(options.association_tolerance >= 0)) {
    Fail("EvaluateResultFolder", "association tolerance must be >= 0, got " +
                                     std::to_string(options.association_tolerance));
  }
  if (!(options.max_depth >= 0)) {
    Fail("EvaluateResultFolder",
         "max depth must be >= 0, got " + std::to_string(options.max_depth));
  }
  const std::string keyframes_file = Join(result_dir, "keyframes.txt");
  const std::string result_camera_file = Join(result_dir, "camera.txt");
  const std::string dataset_camera_file = Join(dataset_dir, "camera.txt");
  const std::string depth_list_file = Join(dataset_dir, "depth.txt");

  const std::vector<KeyframeEntry> keyframes = ReadKeyframeList(keyframes_file);
  if (!fs::exists(result_camera_file)) Fail(result_camera_file, "missing result camera file");
  const PinholeCamera camera = ReadCameraFile(result_camera_file);
  const PinholeCamera dataset_camera = ReadCameraFile(dataset_camera_file);
  CheckSameCamera(camera, result_camera_file, dataset_camera, dataset_camera_file);
  if (!fs::exists(depth_list_file)) {
    Fail(depth_list_file, "missing: the dataset has no ground-truth depth");
  }
  const std::vector<TimedPath> gt_list = ReadTimedPathList(depth_list_file);

  // Images only for the panels; a dataset whose images cannot be associated
  // still gets panels (with an empty image tile) and a note.
  std::unique_ptr<TumDataset> images;
  ResultEvaluation result;
  if (!options.panel_dir.empty()) {
    std::error_code ec;
    fs::create_directories(options.panel_dir, ec);
    if (ec) Fail(options.panel_dir, "cannot create panel folder: " + ec.message());
    try {
      DatasetOptions dataset_options;
      dataset_options.association_tolerance = options.association_tolerance;
      images = std::make_unique<TumDataset>(dataset_dir, dataset_options);
    } catch (const DatasetError& e) {
      result.notes.push_back(std::string("panels without keyframe images: ") + e.what());
    }
  }

  DepthErrorAccumulator overall;
  for (size_t i = 0; i < keyframes.size(); ++i) {
    const KeyframeEntry& kf = keyframes[i];
    KeyframeEvaluation ke;
    ke.timestamp = kf.timestamp;
    ke.depth_file = Join(result_dir, kf.depth_path);
    if (!fs::exists(ke.depth_file)) {
      Fail(keyframes_file, "keyframe " + FormatTimestamp(kf.timestamp) + ": depth map " +
                               ke.depth_file + " does not exist");
    }
    const long gi = NearestWithin(gt_list, kf.timestamp, options.association_tolerance);
    if (gi < 0) {
      result.skipped.push_back("keyframe " + FormatTimestamp(kf.timestamp) +
                               ": no ground-truth depth in " + depth_list_file + " within " +
                               std::to_string(options.association_tolerance) + " s");
      if (options.progress) options.progress(i + 1, keyframes.size());
      continue;
    }
    ke.gt_timestamp = gt_list[static_cast<size_t>(gi)].timestamp;
    ke.gt_file = Join(dataset_dir, gt_list[static_cast<size_t>(gi)].path);

    cv::Mat est = ReadDepthPng(ke.depth_file);
    CheckMapSize(est, camera, ke.depth_file, result_camera_file);
    if (options.depth_scale != 1.0) est *= options.depth_scale;
    cv::Mat gt = ReadDepthPng(ke.gt_file);
    CheckMapSize(gt, camera, ke.gt_file, dataset_camera_file + " (undistorted)");
    if (options.max_depth > 0) {
      gt.setTo(std::numeric_limits<float>::quiet_NaN(), gt > options.max_depth);
    }
    DepthErrorAccumulator acc;
    acc.Add(est, gt);
    ke.stats = acc.Stats();
    overall.Merge(acc);

    if (!options.panel_dir.empty()) {
      cv::Mat image;
      if (images) {
        const auto& frames = images->frames();
        size_t best = 0;
        for (size_t f = 1; f < frames.size(); ++f) {
          if (std::abs(frames[f].timestamp - kf.timestamp) <
              std::abs(frames[best].timestamp - kf.timestamp)) {
            best = f;
          }
        }
        if (!frames.empty() &&
            std::abs(frames[best].timestamp - kf.timestamp) <= options.association_tolerance) {
          image = images->LoadImage(best);
        }
      }
      const std::string title = "keyframe " + FormatTimestamp(kf.timestamp) + "   density " +
                                Fixed(100 * ke.stats.density, 1) + "%   median err " +
                                Fixed(100 * ke.stats.median_rel_error, 2) + "%   within 5% " +
                                Fixed(100 * ke.stats.within5, 1) + "%";
      const cv::Mat panel =
          RenderKeyframePanel(image, gt, est, title, options.max_depth, options.error_scale_max);
      ke.panel_file = Join(options.panel_dir, FormatTimestamp(kf.timestamp) + ".png");
      if (!cv::imwrite(ke.panel_file, panel)) Fail(ke.panel_file, "cannot write panel");
    }
    result.keyframes.push_back(std::move(ke));
    if (options.progress) options.progress(i + 1, keyframes.size());
  }
  result.overall = overall.Stats();
  if (!options.panel_dir.empty() && !result.keyframes.empty()) {
    result.overview_file = Join(options.panel_dir, "overview.png");
    if (!cv::imwrite(result.overview_file, RenderOverviewPlot(result))) {
      Fail(result.overview_file, "cannot write overview plot");
    }
  }
  return result;
}

// ---- text output ---------------------------------------------------------

std::string FormatSummaryLine(const ResultEvaluation& e) {
  const DepthErrorStats& s = e.overall;
  char buf[320];
  std::snprintf(buf, sizeof(buf),
                "EVAL keyframes=%zu density=%.4f median_rel_err=%.5f mean_rel_err=%.5f "
                "within5=%.4f within10=%.4f points=%lld",
                e.keyframes.size(), s.density, s.median_rel_error, s.mean_rel_error, s.within5,
                s.within10, static_cast<long long>(s.points));
  return buf;
}

std::string FormatTable(const ResultEvaluation& e) {
  std::ostringstream o;
  char buf[256];
  std::snprintf(buf, sizeof(buf), "%-18s %8s %10s %10s %8s %8s %10s\n", "keyframe", "density",
                "median", "mean", "<=5%", "<=10%", "points");
  o << buf;
  auto row = [&](const std::string& name, const DepthErrorStats& s) {
    std::snprintf(buf, sizeof(buf), "%-18s %8.4f %10.5f %10.5f %8.4f %8.4f %10lld\n", name.c_str(),
                  s.density, s.median_rel_error, s.mean_rel_error, s.within5, s.within10,
                  static_cast<long long>(s.points));
    o << buf;
  };
  for (const KeyframeEvaluation& k : e.keyframes) row(FormatTimestamp(k.timestamp), k.stats);
  row("overall", e.overall);
  return o.str();
}

void WriteEvaluationCsv(const std::string& file, const ResultEvaluation& e) {
  std::ofstream out(file);
  if (!out) Fail(file, "cannot open for writing");
  out << "keyframe,gt_timestamp,density,median_rel_err,mean_rel_err,within5,within10,points,"
         "estimated_pixels,gt_pixels,total_pixels\n";
  auto row = [&](const std::string& name, const std::string& gt, const DepthErrorStats& s) {
    out << name << "," << gt << "," << Fixed(s.density, 6) << "," << Fixed(s.median_rel_error, 7)
        << "," << Fixed(s.mean_rel_error, 7) << "," << Fixed(s.within5, 6) << ","
        << Fixed(s.within10, 6) << "," << s.points << "," << s.estimated_pixels << ","
        << s.gt_pixels << "," << s.total_pixels << "\n";
  };
  for (const KeyframeEvaluation& k : e.keyframes) {
    row(FormatTimestamp(k.timestamp), FormatTimestamp(k.gt_timestamp), k.stats);
  }
  row("overall", "", e.overall);
  out.close();
  if (!out) Fail(file, "write failed");
}

// ---- pictures ------------------------------------------------------------

namespace {

const cv::Scalar kWhite(255, 255, 255);
const cv::Scalar kBackground(40, 40, 40);
const cv::Vec3b kNoGtGrey(80, 80, 80);

/// The 256 colours of an OpenCV colour map (1x256 CV_8UC3).
cv::Mat ColormapLut(int colormap) {
  cv::Mat ramp(1, 256, CV_8UC1), lut;
  for (int i = 0; i < 256; ++i) ramp.at<uchar>(0, i) = static_cast<uchar>(i);
  cv::applyColorMap(ramp, lut, colormap);
  return lut;
}

int ToIndex(double v, double lo, double hi) {
  const double f = hi > lo ? (v - lo) / (hi - lo) : 0.0;
  return static_cast<int>(std::lround(std::clamp(f, 0.0, 1.0) * 255.0));
}

/// 1, 2, 2.5 or 5 times a power of ten, about range / target.
double NiceStep(double range, int target) {
  const double raw = range / std::max(1, target);
  const double p = std::pow(10.0, std::floor(std::log10(raw)));
  for (double m : {1.0, 2.0, 2.5, 5.0, 10.0}) {
    if (m * p >= raw) return m * p;
  }
  return 10 * p;
}

/// Enough decimals to tell ticks `step` apart (2.5-steps need one more).
std::string TickLabel(double v, double step) {
  const double exponent = std::floor(std::log10(step) + 1e-9);
  const double mantissa = step / std::pow(10.0, exponent);
  int digits = std::max(0, static_cast<int>(-exponent));
  if (std::abs(mantissa - 2.5) < 1e-6) digits += 1;
  if (std::abs(v) < 1e-9 * step) v = 0;  // no "-0"
  return Fixed(v, digits);
}

void PutText(cv::Mat& img, const std::string& text, cv::Point org, double scale,
             const cv::Scalar& color = kWhite) {
  cv::putText(img, text, org, cv::FONT_HERSHEY_SIMPLEX, scale, color, 1, cv::LINE_AA);
}

/// A horizontal colour bar in `area` from lo to hi with ticks and labels.
void DrawColorBar(cv::Mat& canvas, const cv::Rect& area, int colormap, double lo, double hi,
                  double scale_hi, const std::string& caption, double label_factor,
                  const std::string& last_suffix) {
  const int bar_h = 14;
  const cv::Rect bar(area.x + 10, area.y + 22, area.width - 20, bar_h);
  PutText(canvas, caption, {area.x + 10, area.y + 15}, 0.45);
  const cv::Mat lut = ColormapLut(colormap);
  for (int x = 0; x < bar.width; ++x) {
    const double v = lo + (scale_hi - lo) * x / std::max(1, bar.width - 1);
    const cv::Vec3b c = lut.at<cv::Vec3b>(0, ToIndex(v, lo, scale_hi));
    cv::line(canvas, {bar.x + x, bar.y}, {bar.x + x, bar.y + bar_h - 1},
             cv::Scalar(c[0], c[1], c[2]));
  }
  cv::rectangle(canvas, bar, kWhite, 1);
  const double step = NiceStep((hi - lo) * label_factor, 5) / label_factor;
  const double first = std::ceil(lo / step - 1e-9) * step;
  for (double v = first; v <= hi + 1e-9 * step; v += step) {
    const int x =
        bar.x + static_cast<int>(std::lround((v - lo) / (scale_hi - lo) * (bar.width - 1)));
    cv::line(canvas, {x, bar.y + bar_h}, {x, bar.y + bar_h + 4}, kWhite);
    std::string label = TickLabel(v * label_factor, step * label_factor);
    if (!last_suffix.empty() && v + step > hi + 1e-9 * step) label += last_suffix;
    int baseline = 0;
    const cv::Size ts = cv::getTextSize(label, cv::FONT_HERSHEY_SIMPLEX, 0.4, 1, &baseline);
    const int tx = std::clamp(x - ts.width / 2, area.x, area.x + area.width - ts.width);
    PutText(canvas, label, {tx, bar.y + bar_h + 18}, 0.4);
  }
}

cv::Mat ToBgr(const cv::Mat& m) {
  cv::Mat out;
  if (m.channels() == 1) {
    cv::cvtColor(m, out, cv::COLOR_GRAY2BGR);
  } else {
    out = m.clone();
  }
  return out;
}

void Label(cv::Mat& tile, const std::string& text) {
  int baseline = 0;
  const cv::Size ts = cv::getTextSize(text, cv::FONT_HERSHEY_SIMPLEX, 0.5, 1, &baseline);
  cv::rectangle(tile, {0, 0}, {ts.width + 8, ts.height + 10}, cv::Scalar(0, 0, 0), cv::FILLED);
  PutText(tile, text, {4, ts.height + 4}, 0.5);
}

/// Finite positive min and max of m (returns false if none).
bool DepthRange(const cv::Mat& m, double* lo, double* hi) {
  bool any = false;
  for (int y = 0; y < m.rows; ++y) {
    const float* p = m.ptr<float>(y);
    for (int x = 0; x < m.cols; ++x) {
      if (!IsValidDepth(p[x])) continue;
      if (!any) {
        *lo = *hi = p[x];
        any = true;
      }
      *lo = std::min<double>(*lo, p[x]);
      *hi = std::max<double>(*hi, p[x]);
    }
  }
  return any;
}

}  // namespace

cv::Mat ColorizeDepth(const cv::Mat& depth_m, double min_m, double max_m) {
  const cv::Mat lut = ColormapLut(cv::COLORMAP_TURBO);
  cv::Mat out(depth_m.size(), CV_8UC3, cv::Scalar(0, 0, 0));
  for (int y = 0; y < depth_m.rows; ++y) {
    const float* d = depth_m.ptr<float>(y);
    cv::Vec3b* o = out.ptr<cv::Vec3b>(y);
    for (int x = 0; x < depth_m.cols; ++x) {
      if (IsValidDepth(d[x])) o[x] = lut.at<cv::Vec3b>(0, ToIndex(d[x], min_m, max_m));
    }
  }
  return out;
}

cv::Mat ColorizeError(const cv::Mat& rel_err, const cv::Mat& est_valid, double max_err) {
  const cv::Mat lut = ColormapLut(cv::COLORMAP_PLASMA);
  cv::Mat out(rel_err.size(), CV_8UC3, cv::Scalar(0, 0, 0));
  for (int y = 0; y < rel_err.rows; ++y) {
    const float* e = rel_err.ptr<float>(y);
    const uchar* v = est_valid.empty() ? nullptr : est_valid.ptr<uchar>(y);
    cv::Vec3b* o = out.ptr<cv::Vec3b>(y);
    for (int x = 0; x < rel_err.cols; ++x) {
      if (std::isfinite(e[x])) {
        o[x] = lut.at<cv::Vec3b>(0, ToIndex(e[x], 0.0, max_err));
      } else if (v && v[x]) {
        o[x] = kNoGtGrey;
      }
    }
  }
  return out;
}

cv::Mat RenderKeyframePanel(const cv::Mat& image, const cv::Mat& gt_m, const cv::Mat& est_m,
                            const std::string& title, double max_depth, double max_err) {
  CheckPair(est_m, gt_m);
  const int w = gt_m.cols, h = gt_m.rows;
  // Small maps are magnified (nearest neighbour) so that labels fit.
  const int zoom = std::max(1, (360 + w - 1) / w);
  const int tw = w * zoom, th = h * zoom;

  double lo = 0, hi = 1;
  if (!DepthRange(gt_m, &lo, &hi) && !DepthRange(est_m, &lo, &hi)) {
    lo = 0;
    hi = 1;
  }
  if (max_depth > 0) hi = std::min(hi, max_depth);
  if (!(hi > lo)) {
    lo = std::max(0.0, lo - 0.5);
    hi = lo + 1.0;
  }

  cv::Mat est_valid(est_m.size(), CV_8UC1);
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x)
      est_valid.at<uchar>(y, x) = IsValidDepth(est_m.at<float>(y, x)) ? 255 : 0;
  }
  cv::Mat tiles[4];
  if (!image.empty() && image.cols == w && image.rows == h) {
    tiles[0] = ToBgr(image);
  } else {
    tiles[0] = cv::Mat(h, w, CV_8UC3, kBackground);
  }
  tiles[1] = ColorizeDepth(gt_m, lo, hi);
  tiles[2] = ColorizeDepth(est_m, lo, hi);
  tiles[3] = ColorizeError(RelativeErrorMap(est_m, gt_m), est_valid, max_err);
  static const char* kNames[4] = {"keyframe image", "ground truth depth", "estimated depth",
                                  "relative error"};

  const int title_h = 30, legend_h = 64;
  cv::Mat canvas(title_h + 2 * th + legend_h, 2 * tw, CV_8UC3, kBackground);
  PutText(canvas, title, {8, 20}, 0.5);
  for (int i = 0; i < 4; ++i) {
    cv::Mat big;
    cv::resize(tiles[i], big, cv::Size(tw, th), 0, 0, cv::INTER_NEAREST);
    std::string name = kNames[i];
    if (i == 0 && (image.empty() || image.cols != w || image.rows != h)) name += " (not found)";
    Label(big, name);
    big.copyTo(canvas(cv::Rect((i % 2) * tw, title_h + (i / 2) * th, tw, th)));
  }
  const int ly = title_h + 2 * th;
  DrawColorBar(canvas, cv::Rect(0, ly, tw, legend_h), cv::COLORMAP_TURBO, lo, hi, hi,
               "depth [m] (ground truth and estimate; black = unknown)", 1.0, "");
  DrawColorBar(canvas, cv::Rect(tw, ly, tw, legend_h), cv::COLORMAP_PLASMA, 0.0, max_err, max_err,
               "|d_est - d_gt| / d_gt [%] (grey = no ground truth)", 100.0, "+");
  return canvas;
}

cv::Mat RenderOverviewPlot(const ResultEvaluation& e) {
  const int width = 960, height = 580, left = 80, right = 30, top = 64, gap = 60, bottom = 50;
  const int plot_h = (height - top - gap - bottom) / 2, plot_w = width - left - right;
  cv::Mat canvas(height, width, CV_8UC3, cv::Scalar(255, 255, 255));
  const cv::Scalar black(0, 0, 0), grid(220, 220, 220);
  cv::putText(
      canvas,
      "depth evaluation per keyframe (" + std::to_string(e.keyframes.size()) + " keyframes)",
      {left, 25}, cv::FONT_HERSHEY_SIMPLEX, 0.6, black, 1, cv::LINE_AA);
  if (e.keyframes.empty()) return canvas;
  const double t0 = e.keyframes.front().timestamp;
  double x_hi = e.keyframes.back().timestamp - t0;
  double x_lo = 0;
  if (!(x_hi > 0)) {
    x_lo = -0.5;
    x_hi = 0.5;
  }
  struct Series {
    std::string name;
    double factor, overall;
    const char* unit;
    cv::Scalar color;
    double (*get)(const DepthErrorStats&);
  };
  const Series series[2] = {
      {"density", 100.0, e.overall.density, "%", cv::Scalar(180, 100, 30),
       [](const DepthErrorStats& s) { return s.density; }},
      {"median relative error", 100.0, e.overall.median_rel_error, "%", cv::Scalar(40, 40, 200),
       [](const DepthErrorStats& s) { return s.median_rel_error; }},
  };
  for (int p = 0; p < 2; ++p) {
    const Series& s = series[p];
    const cv::Rect r(left, top + p * (plot_h + gap), plot_w, plot_h);
    double y_hi = s.overall;
    for (const KeyframeEvaluation& k : e.keyframes) y_hi = std::max(y_hi, s.get(k.stats));
    y_hi = y_hi > 0 ? y_hi * 1.1 : 1.0;
    auto px = [&](double t) {
      return r.x + static_cast<int>(std::lround((t - x_lo) / (x_hi - x_lo) * (r.width - 1)));
    };
    auto py = [&](double v) {
      return r.y + r.height - 1 - static_cast<int>(std::lround(v / y_hi * (r.height - 1)));
    };
    const double ystep = NiceStep(y_hi * s.factor, 5) / s.factor;
    for (double v = 0; v <= y_hi + 1e-12; v += ystep) {
      cv::line(canvas, {r.x, py(v)}, {r.x + r.width - 1, py(v)}, grid);
      cv::putText(canvas, TickLabel(v * s.factor, ystep * s.factor), {r.x - 55, py(v) + 4},
                  cv::FONT_HERSHEY_SIMPLEX, 0.4, black, 1, cv::LINE_AA);
    }
    const double xstep = NiceStep(x_hi - x_lo, 8);
    for (double t = std::ceil(x_lo / xstep) * xstep; t <= x_hi + 1e-9; t += xstep) {
      cv::line(canvas, {px(t), r.y + r.height}, {px(t), r.y + r.height + 4}, black);
      cv::putText(canvas, TickLabel(t, xstep), {px(t) - 10, r.y + r.height + 18},
                  cv::FONT_HERSHEY_SIMPLEX, 0.4, black, 1, cv::LINE_AA);
    }
    cv::rectangle(canvas, r, black, 1);
    // Pooled value as a dashed line.
    const int yo = py(s.overall);
    for (int x = r.x; x < r.x + r.width; x += 12) {
      cv::line(canvas, {x, yo}, {std::min(x + 6, r.x + r.width - 1), yo}, s.color, 1);
    }
    std::vector<cv::Point> pts;
    for (const KeyframeEvaluation& k : e.keyframes) {
      pts.emplace_back(px(k.timestamp - t0), py(s.get(k.stats)));
    }
    if (pts.size() > 1) cv::polylines(canvas, pts, false, s.color, 2, cv::LINE_AA);
    for (const cv::Point& q : pts) cv::circle(canvas, q, 3, s.color, cv::FILLED, cv::LINE_AA);
    cv::putText(
        canvas,
        s.name + " [" + s.unit + "], dashed: pooled " + Fixed(s.overall * s.factor, 2) + s.unit,
        {r.x + 5, r.y - 6}, cv::FONT_HERSHEY_SIMPLEX, 0.5, s.color, 1, cv::LINE_AA);
  }
  cv::putText(canvas, "time since first keyframe [s]", {left + plot_w / 2 - 110, height - 10},
              cv::FONT_HERSHEY_SIMPLEX, 0.5, black, 1, cv::LINE_AA);
  return canvas;
}

}  // namespace fdm
