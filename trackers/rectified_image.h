#pragma once

#include <vector>

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include <facetrack/core/frontal_raster.h>
#include <facetrack/core/camera.h>
#include <facetrack/core/pose.h>

namespace facetrack {

// A rectangle of the model's frontal view sampled on a fixed grid (thesis
// section 4.3.1): the rectified image of a feature. The grid's surface points
// are taken on the model's shape at initialisation and follow its later
// deformation, so that with the right animation units the rectified image of
// a moving mouth is the initial one (the thesis's "reconstruction").
class RectifiedRegion {
 public:
  RectifiedRegion() = default;
  // eq. 37-39: cols x rows cells over [min_xy, max_xy] (model units) of shape.
  RectifiedRegion(const Eigen::Matrix3Xd& shape, const std::vector<Eigen::Vector3i>& triangles,
                  const Eigen::Vector2d& min_xy, const Eigen::Vector2d& max_xy, int cols, int rows);

  // eq. 41: the rectified image (CV_32FC1, rows x cols) of `image` (CV_32FC1)
  // with the model deformed to `shape` at `pose`; cells off the model, on
  // back-facing triangles or outside the image are 0 in `mask` (CV_8UC1, 255
  // elsewhere) and take the nearest border value in the image. Non-empty
  // `windows` (rectified pixels) limit the cells rendered to those inside
  // one of them; the others are 0 in both.
  void Render(const cv::Mat& image, const Eigen::Matrix3Xd& shape, const std::vector<Eigen::Vector3i>& triangles,
              const Pose& pose, const Camera& camera, cv::Mat* rectified, cv::Mat* mask,
              const std::vector<cv::Rect>& windows = {}) const;

  // Rectified pixel (column, row) of a model point in the frontal view, and back.
  Eigen::Vector2d ToPixel(const Eigen::Vector2d& model_xy) const;
  Eigen::Vector2d ToModel(const Eigen::Vector2d& pixel) const;
  // Model units per rectified pixel, along x and along y (eq. 44's r).
  Eigen::Vector2d step() const { return step_; }
  int cols() const { return grid_.cols; }
  int rows() const { return grid_.rows; }

 private:
  Eigen::Vector2d min_xy_ = Eigen::Vector2d::Zero();
  Eigen::Vector2d max_xy_ = Eigen::Vector2d::Zero();
  Eigen::Vector2d step_ = Eigen::Vector2d::Ones();
  SurfaceGrid grid_;
};

// A feature's motion blur in a frame (not in the thesis): the line, in
// `region`'s rectified pixels, that the model point `centre` (of the deformed
// model) sweeps while the shutter is open, from its motion between the
// poses of the frame before (`from`) and of this one (`to`), times
// `shutter`, the exposure's share of the frame interval (0..1).
Eigen::Vector2d RegionBlur(const RectifiedRegion& region, const Eigen::Vector3d& centre, const Pose& from,
                           const Pose& to, const Camera& camera, double shutter);

// `image` (CV_32FC1) averaged along `line` (pixels) centred on each pixel,
// the border replicated: the motion blur of that sweep. A line shorter
// than half a pixel leaves the image as it is. Non-empty `windows` limit
// the pixels blurred to those inside one of them; the others keep the
// image's values.
cv::Mat BlurAlong(const cv::Mat& image, const Eigen::Vector2d& line, const std::vector<cv::Rect>& windows = {});

// The same for `region` of `image` alone, into that region of *out (not
// the image; allocated at the image's size and CV_32FC1 where it is not):
// its other pixels are left as they were. The pixels around the region are
// read where the image has them.
void BlurAlongInto(const cv::Mat& image, const Eigen::Vector2d& line, const cv::Rect& region, cv::Mat* out);

}  // namespace facetrack
