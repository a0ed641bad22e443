#pragma once

#include <Eigen/Core>
#include <opencv2/core.hpp>
#include <vector>

#include <facetrack/core/camera.h>
#include <facetrack/core/pose.h>

namespace facetrack {

// Draws the model's triangles at a pose, through `camera` (core/camera.h),
// into a BGR image. Back-facing triangles are skipped
// when `front_only`.
void DrawWireframe(const Eigen::Matrix3Xd& shape, const std::vector<Eigen::Vector3i>& triangles, const Pose& pose,
                   const Camera& camera, const cv::Scalar& color, bool front_only, cv::Mat* image);

// Draws the model axes at the model origin: x red, y green, z blue, each
// `length` model units long.
void DrawPoseAxes(const Pose& pose, const Camera& camera, double length, cv::Mat* image);

// A grey or 16-bit or 4-channel image as 8-bit BGR, for drawing on.
cv::Mat ToBgr8(const cv::Mat& image);

}  // namespace facetrack
