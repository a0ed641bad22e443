#include "tools/eval/plot.h"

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
  const double factor[6] = {180.0 / M_PI, 180.0 / M_PI, 180.0 / M_PI, 1.0, 1.0, 1.0};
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

}  // namespace facetrack
