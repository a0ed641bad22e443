#pragma once

#include <cmath>

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include <facetrack/core/camera.h>
#include <facetrack/core/pose.h>

namespace facetrack {

// A frame reduced by a factor f >= 1, a whole number or a half (1.5, 2.5),
// and the map between its pixels and the frame's. With the pixel convention
// of docs/conventions.md (the centre of the top-left pixel is (0, 0)), the
// reduced pixel x covers the frame's pixels from f x to f x + f, whose
// centre is
//   x_frame = f * x_reduced + (f - 1) / 2,
// as cv::resize maps them (cv::INTER_AREA averaging the block, or
// cv::INTER_LINEAR sampling its centre). A pose and a camera map with it:
// (tx, ty) and (cx, cy) as points, s and fx, fy times f, the rotation as it
// is. So a model point projects through the reduced pose and camera to the
// reduced image of where it projects in the frame, under weak perspective
// and the pinhole alike (the pinhole's depth fx / s does not change).
struct ImageScale {
  double factor = 1.0;  // >= 1, a multiple of 0.5.

  bool reduces() const { return factor > 1.0; }
  bool whole() const { return factor == static_cast<int>(factor); }  // An integer factor.
  double offset() const { return 0.5 * (factor - 1.0); }
  // Reduced pixels whose boxes start and end on whole frame pixels: even
  // ones for a half factor, any for a whole one.
  int grain() const { return whole() ? 1 : 2; }
  // The reduced image's size: what the frame's pixels fill, on the grain.
  cv::Size Reduced(const cv::Size& frame) const {
    const int g = grain();
    return {static_cast<int>(frame.width / factor) / g * g, static_cast<int>(frame.height / factor) / g * g};
  }

  Eigen::Vector2d ToFrame(const Eigen::Vector2d& p) const { return factor * p + Eigen::Vector2d::Constant(offset()); }
  Eigen::Vector2d FromFrame(const Eigen::Vector2d& p) const {
    return (p - Eigen::Vector2d::Constant(offset())) / factor;
  }
  // A box of reduced pixels as the frame's pixels it covers (its corners on
  // the grain, the box is covered exactly), and a box of the frame as the
  // reduced pixels that overlap it.
  cv::Rect ToFrame(const cv::Rect& r) const {
    const int x0 = static_cast<int>(std::floor(r.x * factor)), y0 = static_cast<int>(std::floor(r.y * factor));
    const int x1 = static_cast<int>(std::ceil((r.x + r.width) * factor));
    const int y1 = static_cast<int>(std::ceil((r.y + r.height) * factor));
    return {x0, y0, x1 - x0, y1 - y0};
  }
  cv::Rect FromFrame(const cv::Rect& r) const {
    if (r.empty()) return cv::Rect();
    const int x0 = static_cast<int>(std::floor(r.x / factor)), y0 = static_cast<int>(std::floor(r.y / factor));
    const int x1 = static_cast<int>(std::ceil((r.x + r.width) / factor));
    const int y1 = static_cast<int>(std::ceil((r.y + r.height) / factor));
    return {x0, y0, x1 - x0, y1 - y0};
  }
  // The box grown to the grain, clipped to `bounds`.
  cv::Rect OnGrain(const cv::Rect& r, const cv::Rect& bounds) const {
    const int g = grain();
    const int x0 = r.x / g * g, y0 = r.y / g * g;
    const int x1 = (r.x + r.width + g - 1) / g * g, y1 = (r.y + r.height + g - 1) / g * g;
    return cv::Rect(x0, y0, x1 - x0, y1 - y0) & bounds;  // bounds on the grain (Reduced()) keep it there.
  }

  Pose ToFrame(const Pose& p) const { return Map(p, factor, offset()); }
  Pose FromFrame(const Pose& p) const { return Map(p, 1.0 / factor, -offset() / factor); }
  Camera ToFrame(const Camera& c) const { return Map(c, factor, offset()); }
  Camera FromFrame(const Camera& c) const { return Map(c, 1.0 / factor, -offset() / factor); }

 private:
  // x -> k x + b for the positions, times k for the lengths.
  static Pose Map(Pose p, double k, double b) {
    p.params[Pose::kScale] *= k;
    p.params[Pose::kTx] = k * p.params[Pose::kTx] + b;
    p.params[Pose::kTy] = k * p.params[Pose::kTy] + b;
    return p;
  }
  static Camera Map(Camera c, double k, double b) {
    if (!c.pinhole()) return c;
    c.fx *= k;
    c.fy *= k;
    c.cx = k * c.cx + b;
    c.cy = k * c.cy + b;
    return c;
  }
};

}  // namespace facetrack
