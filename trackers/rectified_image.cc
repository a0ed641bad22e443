#include <facetrack/trackers/rectified_image.h>

#include <algorithm>

#include <glog/logging.h>

#include <facetrack/core/image_sampling.h>

namespace facetrack {

RectifiedRegion::RectifiedRegion(const Eigen::Matrix3Xd& shape, const std::vector<Eigen::Vector3i>& triangles,
                                 const Eigen::Vector2d& min_xy, const Eigen::Vector2d& max_xy, int cols, int rows)
    : min_xy_(min_xy), max_xy_(max_xy) {
  CHECK_GT(cols, 0);
  CHECK_GT(rows, 0);
  step_ = Eigen::Vector2d((max_xy.x() - min_xy.x()) / cols, (max_xy.y() - min_xy.y()) / rows);  // eq. 38
  grid_ = MakeSurfaceGrid(FrontalRaster(shape, triangles), min_xy, max_xy, cols, rows);         // eq. 37, 39
}

Eigen::Vector2d RectifiedRegion::ToPixel(const Eigen::Vector2d& model_xy) const {
  // Cell (c, r) has its centre at x_min + (c + 0.5) step_x, y_max - (r + 0.5) step_y.
  return Eigen::Vector2d((model_xy.x() - min_xy_.x()) / step_.x() - 0.5, (max_xy_.y() - model_xy.y()) / step_.y() - 0.5);
}

Eigen::Vector2d RectifiedRegion::ToModel(const Eigen::Vector2d& pixel) const {
  return Eigen::Vector2d(min_xy_.x() + (pixel.x() + 0.5) * step_.x(), max_xy_.y() - (pixel.y() + 0.5) * step_.y());
}

void RectifiedRegion::Render(const cv::Mat& image, const Eigen::Matrix3Xd& shape,
                             const std::vector<Eigen::Vector3i>& triangles, const Pose& pose, const Camera& camera,
                             cv::Mat* rectified, cv::Mat* mask, const std::vector<cv::Rect>& windows) const {
  CHECK_EQ(image.type(), CV_32FC1);
  rectified->create(grid_.rows, grid_.cols, CV_32FC1);
  mask->create(grid_.rows, grid_.cols, CV_8UC1);
  rectified->setTo(0.0);
  mask->setTo(0);
  const PoseCamera<double> view(pose.data(), camera);
  const std::vector<bool> front = FrontFacingTriangles(shape, triangles, view.rotation, view.Viewer());
  const auto render = [&](const SurfaceGrid::Cell& cell) {
    const Eigen::Vector2d uv = view.Project(cell.point.On(shape, triangles));
    rectified->at<float>(cell.row, cell.col) = static_cast<float>(SampleBilinear(image, uv.x(), uv.y()));  // eq. 41
    const bool seen = front[cell.point.triangle] && InsideImage(uv.x(), uv.y(), image.cols, image.rows);
    mask->at<uint8_t>(cell.row, cell.col) = seen ? 255 : 0;
  };
  if (windows.empty()) {
    for (const SurfaceGrid::Cell& cell : grid_.cells) render(cell);
    return;
  }
  // The windows' cells only, each once, found through the grid's index.
  cv::Mat wanted = cv::Mat::zeros(grid_.rows, grid_.cols, CV_8UC1);
  for (const cv::Rect& w : windows) wanted(w & cv::Rect(0, 0, grid_.cols, grid_.rows)).setTo(1);
  for (int row = 0; row < grid_.rows; ++row) {
    const uint8_t* want = wanted.ptr<uint8_t>(row);
    const int* index = grid_.index.data() + static_cast<size_t>(row) * grid_.cols;
    for (int col = 0; col < grid_.cols; ++col) {
      if (want[col] && index[col] >= 0) render(grid_.cells[index[col]]);
    }
  }
}

}  // namespace facetrack
