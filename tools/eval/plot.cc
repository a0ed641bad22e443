#include <facetrack/tools/eval/plot.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <opencv2/imgproc.hpp>

namespace facetrack {

cv::Mat PlotSequence(const std::string& title, const std::vector<TrackingRow>& tracked,
                     const std::vector<TrackingRow>& truth) {
  constexpr int kPanelW = 420, kPanelH = 200, kMargin = 36, kTitle = 56;
  cv::Mat canvas(kTitle + 2 * (kPanelH + kMargin), 3 * (kPanelW + kMargin), CV_8UC3, cv::Scalar(255, 255, 255));
  cv::putText(canvas, title, cv::Point(10, 22), cv::FONT_HERSHEY_SIMPLEX, 0.6, cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
  const char* names[6] = {"rx (deg)", "ry (deg)", "rz (deg)", "s (px/unit)", "tx (px)", "ty (px)"};
  const double factor[6] = {kDegreesPerRadian, kDegreesPerRadian, kDegreesPerRadian, 1.0, 1.0, 1.0};
  std::map<int, const TrackingRow*> by_frame;
  for (const TrackingRow& r : tracked) by_frame[r.frame] = &r;
  int max_frame = 1;
  for (const TrackingRow& g : truth) max_frame = std::max(max_frame, g.frame);
  for (int k = 0; k < 6; ++k) {
    const cv::Rect panel((k % 3) * (kPanelW + kMargin) + kMargin, kTitle + (k / 3) * (kPanelH + kMargin), kPanelW,
                         kPanelH);
    double lo = std::numeric_limits<double>::infinity(), hi = -lo;
    for (const TrackingRow& g : truth) {
      const double v = g.pose.params[k] * factor[k];
      lo = std::min(lo, v);
      hi = std::max(hi, v);
      const auto it = by_frame.find(g.frame);
      if (it != by_frame.end() && it->second->success) {
        const double t = it->second->pose.params[k] * factor[k];
        if (std::isfinite(t)) {
          lo = std::min(lo, t);
          hi = std::max(hi, t);
        }
      }
    }
    if (!(hi > lo)) {
      lo -= 1.0;
      hi += 1.0;
    }
    const double pad = 0.08 * (hi - lo);
    lo -= pad;
    hi += pad;
    auto to_px = [&](int frame, double v) {
      return cv::Point2d(panel.x + (frame - 1) * (kPanelW - 1.0) / std::max(1, max_frame - 1),
                         panel.y + (hi - v) / (hi - lo) * (kPanelH - 1.0));
    };
    // Lost frames.
    for (const TrackingRow& g : truth) {
      const auto it = by_frame.find(g.frame);
      if (it == by_frame.end() || !it->second->success) {
        const cv::Point2d p = to_px(g.frame, hi);
        cv::rectangle(canvas, cv::Rect(cvRound(p.x), panel.y, std::max(1, kPanelW / max_frame), kPanelH),
                      cv::Scalar(200, 200, 255), cv::FILLED);
      }
    }
    cv::rectangle(canvas, panel, cv::Scalar(0, 0, 0), 1);
    char label[64];
    std::snprintf(label, sizeof(label), "%s  [%.1f, %.1f]", names[k], lo + pad, hi - pad);
    cv::putText(canvas, label, cv::Point(panel.x, panel.y - 6), cv::FONT_HERSHEY_SIMPLEX, 0.45, cv::Scalar(0, 0, 0), 1,
                cv::LINE_AA);
    // Truth, dashed.
    for (size_t i = 1; i < truth.size(); ++i) {
      if ((i / 3) % 2) continue;
      cv::line(canvas, to_px(truth[i - 1].frame, truth[i - 1].pose.params[k] * factor[k]),
               to_px(truth[i].frame, truth[i].pose.params[k] * factor[k]), cv::Scalar(120, 120, 120), 2, cv::LINE_AA);
    }
    // Tracker, solid.
    const TrackingRow* prev = nullptr;
    for (const TrackingRow& r : tracked) {
      if (!r.success) {
        prev = nullptr;
        continue;
      }
      if (prev != nullptr) {
        cv::line(canvas, to_px(prev->frame, prev->pose.params[k] * factor[k]),
                 to_px(r.frame, r.pose.params[k] * factor[k]), cv::Scalar(200, 80, 0), 1, cv::LINE_AA);
      }
      prev = &r;
    }
  }
  return canvas;
}

cv::Mat PlotUnits(const std::string& title, const std::vector<TrackingRow>& rows,
                       const std::vector<std::string>& unit_names, const std::vector<std::pair<int, cv::Mat>>& strip) {
  constexpr int kTileW = 150, kTileH = 90, kMargin = 40, kTitle = 60, kPlotH = 260;
  const int tiles = std::max<int>(1, static_cast<int>(strip.size()));
  const int width = std::max(900, tiles * (kTileW + 6) + 2 * kMargin);
  const int plot_w = width - 2 * kMargin;
  cv::Mat canvas(kTitle + kPlotH + 2 * kMargin + kTileH + 30, width, CV_8UC3, cv::Scalar(255, 255, 255));
  cv::putText(canvas, title, cv::Point(10, 24), cv::FONT_HERSHEY_SIMPLEX, 0.6, cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
  const cv::Rect panel(kMargin, kTitle, plot_w, kPlotH);
  int max_frame = 1;
  double lo = 0.0, hi = 0.0;
  for (const TrackingRow& r : rows) {
    max_frame = std::max(max_frame, r.frame);
    if (!r.success) continue;
    for (double v : r.aus) {
      if (std::isfinite(v)) {
        lo = std::min(lo, v);
        hi = std::max(hi, v);
      }
    }
  }
  if (!(hi > lo)) hi = lo + 1.0;
  const double pad = 0.06 * (hi - lo);
  lo -= pad;
  hi += pad;
  auto to_px = [&](int frame, double v) {
    return cv::Point2d(panel.x + (frame - 1) * (plot_w - 1.0) / std::max(1, max_frame - 1),
                       panel.y + (hi - v) / (hi - lo) * (kPlotH - 1.0));
  };
  // Zero, the strip's frames, the frame.
  cv::line(canvas, to_px(1, 0.0), to_px(max_frame, 0.0), cv::Scalar(210, 210, 210), 1);
  for (const auto& [frame, image] : strip) {
    cv::line(canvas, to_px(frame, lo), to_px(frame, hi), cv::Scalar(170, 220, 170), 1);
  }
  cv::rectangle(canvas, panel, cv::Scalar(0, 0, 0), 1);
  const cv::Scalar colors[] = {cv::Scalar(200, 80, 0), cv::Scalar(0, 0, 220),   cv::Scalar(0, 150, 0),
                               cv::Scalar(160, 0, 160), cv::Scalar(0, 140, 220), cv::Scalar(120, 120, 120)};
  const int label_w = (plot_w - 20) / std::max<int>(1, static_cast<int>(unit_names.size()));
  for (size_t u = 0; u < unit_names.size(); ++u) {
    const cv::Scalar color = colors[u % 6];
    const TrackingRow* prev = nullptr;
    for (const TrackingRow& r : rows) {
      if (!r.success || u >= r.aus.size() || !std::isfinite(r.aus[u])) {
        prev = nullptr;
        continue;
      }
      if (prev != nullptr) {
        cv::line(canvas, to_px(prev->frame, prev->aus[u]), to_px(r.frame, r.aus[u]), color, 1, cv::LINE_AA);
      }
      prev = &r;
    }
    cv::putText(canvas, unit_names[u], cv::Point(panel.x + 10 + static_cast<int>(u) * label_w, panel.y + kPlotH + 22),
                cv::FONT_HERSHEY_SIMPLEX, unit_names.size() > 4 ? 0.4 : 0.5, color, 1, cv::LINE_AA);
  }
  char range[96];
  std::snprintf(range, sizeof(range), "units [%.2f, %.2f], frames 1..%d", lo + pad, hi - pad, max_frame);
  cv::putText(canvas, range, cv::Point(panel.x, panel.y - 6), cv::FONT_HERSHEY_SIMPLEX, 0.45, cv::Scalar(0, 0, 0), 1,
              cv::LINE_AA);
  // The strip, each tile under its frame's place where it fits.
  const int strip_y = kTitle + kPlotH + 2 * kMargin - 10;
  for (size_t k = 0; k < strip.size(); ++k) {
    cv::Mat eight, bgr, tile;
    strip[k].second.convertTo(eight, CV_8U);
    cv::cvtColor(eight, bgr, cv::COLOR_GRAY2BGR);
    cv::resize(bgr, tile, cv::Size(kTileW, kTileH), 0, 0, cv::INTER_LINEAR);
    const int x = kMargin + static_cast<int>(k) * (kTileW + 6);
    tile.copyTo(canvas(cv::Rect(x, strip_y, kTileW, kTileH)));
    cv::line(canvas, to_px(strip[k].first, lo), cv::Point(x + kTileW / 2, strip_y), cv::Scalar(170, 220, 170), 1);
    char label[32];
    std::snprintf(label, sizeof(label), "frame %d", strip[k].first);
    cv::putText(canvas, label, cv::Point(x, strip_y + kTileH + 16), cv::FONT_HERSHEY_SIMPLEX, 0.42,
                cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
  }
  return canvas;
}

}  // namespace facetrack
