#include <facetrack/trackers/head_template.h>

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>

#include <glog/logging.h>

#include <facetrack/core/image_sampling.h>
#include <facetrack/core/option_check.h>
#include <facetrack/solvers/template_cost.h>

namespace facetrack {

bool HeadTemplateOptions::Check(std::string* error) const {
  return OptionCheck("template", error)
      .InRange("grid_step_px", grid_step_px, 1, 200)
      .AtLeast("min_grid_step", min_grid_step, 0.0)
      .Below("min_grid_step", min_grid_step, 0.5)
      .AtLeast("inset", inset, 0.0)
      .Below("inset", inset, 0.5)
      .ok();
}

namespace {

// The template's mean and sum of squared deviations, from its intensities.
void SetIntensityStats(HeadTemplate* head) {
  double sum = 0.0;
  for (double v : head->intensities) sum += v;
  head->mean = head->intensities.empty() ? 0.0 : sum / head->intensities.size();
  head->sum_sq = 0.0;
  for (double v : head->intensities) head->sum_sq += (v - head->mean) * (v - head->mean);
}

}  // namespace

HeadTemplate ExtractHeadTemplate(const cv::Mat& image, const Eigen::Matrix3Xd& shape,
                                 const std::vector<Eigen::Vector3i>& triangles, const Pose& pose, const Camera& camera,
                                 const HeadTemplateOptions& options, const std::vector<bool>& deformable,
                                 double deformable_weight) {
  CHECK_EQ(image.type(), CV_32FC1);
  CHECK(deformable_weight >= 0.0 && deformable_weight <= 1.0) << deformable_weight;
  const FrontalRaster raster(shape, triangles);
  // eq. 37, 38: the grid over the frontal view, its step grid_step_px at the
  // pose's scale, and min_grid_step at the least.
  const double step = std::max(options.grid_step_px / pose.scale(), options.min_grid_step);
  const Eigen::Vector2d lo = raster.min_xy(), hi = raster.max_xy();
  const int cols = std::max(1, static_cast<int>((hi.x() - lo.x()) / step));
  const int rows = std::max(1, static_cast<int>((hi.y() - lo.y()) / step));
  const SurfaceGrid grid = MakeSurfaceGrid(raster, lo, hi, cols, rows);
  const PoseCamera<double> view(pose.data(), camera);
  const std::vector<bool> front = FrontFacingTriangles(shape, triangles, view.rotation, view.Viewer());
  HeadTemplate head;
  for (const SurfaceGrid::Cell& cell : grid.cells) {
    if (!front[cell.point.triangle]) continue;
    double weight = 1.0;
    if (!deformable.empty()) {
      const Eigen::Vector3i& t = triangles[cell.point.triangle];
      if (deformable[t[0]] || deformable[t[1]] || deformable[t[2]]) weight = deformable_weight;
    }
    if (weight == 0.0) continue;
    // Inset: the model's outline runs along the face's silhouette, where the
    // background shows through; a point must have model surface around it.
    const Eigen::Vector3d p = cell.point.On(shape, triangles);
    bool inside = true;
    for (const Eigen::Vector2d& d :
         {Eigen::Vector2d(1, 0), Eigen::Vector2d(-1, 0), Eigen::Vector2d(0, 1), Eigen::Vector2d(0, -1)}) {
      if (!raster.Intersect(p.head<2>() + options.inset * d)) inside = false;
    }
    if (!inside) continue;
    const Eigen::Vector2d uv = view.Project(p);
    if (!InsideImage(uv.x(), uv.y(), image.cols, image.rows)) continue;
    head.points.push_back(cell.point);
    head.intensities.push_back(SampleBilinear(image, uv.x(), uv.y()));
    head.weights.push_back(weight);
    head.pixels.push_back(uv);
  }
  SetIntensityStats(&head);
  return head;
}

HeadTemplate BlurTemplate(const HeadTemplate& head, const cv::Mat& image, const Eigen::Vector2d& line) {
  CHECK_EQ(image.type(), CV_32FC1);
  if (!(line.norm() >= 0.5)) return head;
  // Points at most a pixel apart along the line, as BlurAlong's box filter.
  const int samples = static_cast<int>(std::ceil(line.norm())) + 1;
  HeadTemplate blurred = head;
  for (size_t i = 0; i < head.pixels.size(); ++i) {
    double sum = 0.0;
    for (int k = 0; k < samples; ++k) {
      const Eigen::Vector2d uv = head.pixels[i] + line * (static_cast<double>(k) / (samples - 1) - 0.5);
      sum += SampleBilinear(image, uv.x(), uv.y());
    }
    blurred.intensities[i] = sum / samples;
  }
  SetIntensityStats(&blurred);
  return blurred;
}

std::vector<Eigen::Vector3d> TemplatePoints(const HeadTemplate& head, const Eigen::Matrix3Xd& shape,
                                            const std::vector<Eigen::Vector3i>& triangles) {
  std::vector<Eigen::Vector3d> points;
  points.reserve(head.points.size());
  for (const SurfacePoint& p : head.points) points.push_back(p.On(shape, triangles));
  return points;
}

std::vector<double> SampleAtPoints(const cv::Mat& image, const std::vector<Eigen::Vector3d>& points, const Pose& pose,
                                   const Camera& camera) {
  const PoseCamera<double> view(pose.data(), camera);
  std::vector<double> values;
  values.reserve(points.size());
  for (const Eigen::Vector3d& p : points) {
    const Eigen::Vector2d uv = view.Project(p);
    values.push_back(SampleBilinear(image, uv.x(), uv.y()));
  }
  return values;
}

std::vector<bool> GrazingPoints(const HeadTemplate& head, const Eigen::Matrix3Xd& shape,
                                const std::vector<Eigen::Vector3i>& triangles, const Pose& pose, const Camera& camera,
                                double min_cos) {
  const PoseCamera<double> view(pose.data(), camera);
  const Eigen::Vector4d viewer = view.Viewer();
  std::vector<bool> grazing(head.size(), false);
  for (int i = 0; i < head.size(); ++i) {
    const Eigen::Vector3i& t = triangles[head.points[i].triangle];
    Eigen::Vector3d normal = (shape.col(t[1]) - shape.col(t[0])).cross(shape.col(t[2]) - shape.col(t[0]));
    if (normal.z() < 0.0) normal = -normal;  // Outward: the side the frontal view sees.
    const Eigen::Vector3d n = view.Rotate(normal).normalized();
    const Eigen::Vector3d to_viewer =
        (viewer.head<3>() - viewer.w() * view.Rotate(head.points[i].On(shape, triangles))).normalized();
    grazing[i] = n.dot(to_viewer) < min_cos;
  }
  return grazing;
}

}  // namespace facetrack
