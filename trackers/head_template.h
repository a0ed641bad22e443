#pragma once

#include <vector>

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include <facetrack/core/frontal_raster.h>
#include <facetrack/core/camera.h>
#include <facetrack/core/pose.h>

namespace facetrack {

// The face template of the head tracker (thesis section 4.2.3, figure 5): a
// grid of points projected onto the model in the frontal view, with the
// intensity of each in the frame it was taken from.
struct HeadTemplate {
  std::vector<SurfacePoint> points;  // On the model surface; follow its deformation.
  std::vector<double> intensities;   // I_T, grey levels (of the smoothed frame).
  std::vector<double> weights;       // Each point's weight in the pose fit (TemplateCost), in (0, 1].
  std::vector<Eigen::Vector2d> pixels;  // Where each point was sampled in the template's frame.
  double mean = 0.0;                 // mean of I_T.
  double sum_sq = 0.0;               // sum (I_T - mean)^2.
  int size() const { return static_cast<int>(points.size()); }
};

struct HeadTemplateOptions {
  int grid_step_px = 8;       // Grid spacing at the initial scale, pixels. > 0. 8 gives ~400 points on a 160 px face.
  // The least spacing in model units, whatever the face's size in pixels:
  // it caps the point count (about 460 on a face; the fit's cost goes with
  // it), reached where grid_step_px is finer: above a scale of 133 px per
  // model unit (a face 163 px wide). 0: no cap. >= 0.
  double min_grid_step = 0.06;
  double inset = 0.06;        // Points this close (model units) to the model's outline are left out: background. >= 0.
  bool Check(std::string* error) const;
};

// Extracts the template from a frame (CV_32FC1) at a pose, on a model shape,
// seen through `camera` (core/camera.h). Points on back-facing triangles or
// outside the image are left out. Points on triangles that use a vertex
// marked in `deformable` (one flag per vertex, or empty for none), the parts
// the tracked expressions move, get the weight `deformable_weight` (in
// [0, 1]; 0 leaves them out), the others 1.
HeadTemplate ExtractHeadTemplate(const cv::Mat& image, const Eigen::Matrix3Xd& shape,
                                 const std::vector<Eigen::Vector3i>& triangles, const Pose& pose, const Camera& camera,
                                 const HeadTemplateOptions& options, const std::vector<bool>& deformable = {},
                                 double deformable_weight = 1.0);

// The template as a frame blurred along `line` (pixels) shows it: each
// point's intensity averaged along the line centred where it was sampled,
// in `image`, the frame it was taken from (CV_32FC1). Not in the thesis: the
// template's side of the head fit's motion-blur compensation
// (PipelineOptions::shutter). A line shorter than half a pixel leaves the
// template as it is.
HeadTemplate BlurTemplate(const HeadTemplate& head, const cv::Mat& image, const Eigen::Vector2d& line);

// The 3D positions of the template's points on a shape.
std::vector<Eigen::Vector3d> TemplatePoints(const HeadTemplate& head, const Eigen::Matrix3Xd& shape,
                                            const std::vector<Eigen::Vector3i>& triangles);

// Per template point: its surface faces the camera at less than min_cos
// (the cosine of the angle between its outward normal, the side the
// frontal view sees, and the ray to the camera) at `pose` on `shape`: a
// part the turn shows edge-on, or hides. FrontFacingTriangles' test, with a
// margin and the ray to each point rather than to its triangle's centre.
std::vector<bool> GrazingPoints(const HeadTemplate& head, const Eigen::Matrix3Xd& shape,
                                const std::vector<Eigen::Vector3i>& triangles, const Pose& pose, const Camera& camera,
                                double min_cos);

// The image intensities at the template's points under a pose and camera.
std::vector<double> SampleAtPoints(const cv::Mat& image, const std::vector<Eigen::Vector3d>& points, const Pose& pose,
                                   const Camera& camera);

}  // namespace facetrack
