#include <facetrack/trackers/rectified_image.h>

#include <algorithm>
#include <cmath>
#include <utility>

#include <Eigen/LU>

#include <glog/logging.h>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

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

namespace {

// The offsets and weights of a line's box filter: points spaced at most a
// pixel apart along the line, each split bilinearly over its four pixels.
std::vector<std::pair<cv::Point, float>> LineTaps(const Eigen::Vector2d& line) {
  const int points = static_cast<int>(std::ceil(line.norm())) + 1;
  std::vector<std::pair<cv::Point, float>> taps;
  const auto add = [&](int dx, int dy, double w) {
    if (w <= 0.0) return;
    for (auto& [at, weight] : taps) {
      if (at == cv::Point(dx, dy)) {
        weight += static_cast<float>(w);
        return;
      }
    }
    taps.push_back({cv::Point(dx, dy), static_cast<float>(w)});
  };
  for (int k = 0; k < points; ++k) {
    const Eigen::Vector2d p = line * (static_cast<double>(k) / (points - 1) - 0.5);
    const int x = static_cast<int>(std::floor(p.x())), y = static_cast<int>(std::floor(p.y()));
    const double fx = p.x() - x, fy = p.y() - y, w = 1.0 / points;
    add(x, y, w * (1 - fx) * (1 - fy));
    add(x + 1, y, w * fx * (1 - fy));
    add(x, y + 1, w * (1 - fx) * fy);
    add(x + 1, y + 1, w * fx * fy);
  }
  return taps;
}

}  // namespace

Eigen::Vector2d RegionBlur(const RectifiedRegion& region, const Eigen::Vector3d& centre, const Pose& from,
                           const Pose& to, const Camera& camera, double shutter) {
  const PoseCamera<double> before(from.data(), camera), now(to.data(), camera);
  const Eigen::Vector2d at = now.Project(centre);
  const Eigen::Vector2d moved = at - before.Project(centre);
  // Image pixels per rectified pixel there (rows run down, model y up).
  const Eigen::Vector2d r = region.step();
  Eigen::Matrix2d image_per_cell;
  image_per_cell.col(0) = now.Project(Eigen::Vector3d(centre + Eigen::Vector3d(r.x(), 0, 0))) - at;
  image_per_cell.col(1) = now.Project(Eigen::Vector3d(centre - Eigen::Vector3d(0, r.y(), 0))) - at;
  if (!(std::abs(image_per_cell.determinant()) > 1e-9)) return Eigen::Vector2d::Zero();
  return shutter * image_per_cell.inverse() * moved;
}

void BlurAlongInto(const cv::Mat& image, const Eigen::Vector2d& line, const cv::Rect& region, cv::Mat* out) {
  CHECK_EQ(image.type(), CV_32FC1);
  CHECK(out->data != image.data);
  if (out->size() != image.size() || out->type() != CV_32FC1) out->create(image.size(), CV_32FC1);
  const cv::Rect r = region & cv::Rect(0, 0, image.cols, image.rows);
  if (r.empty()) return;
  cv::Mat into = (*out)(r);
  if (!(line.norm() >= 0.5)) {
    image(r).copyTo(into);
    return;
  }
  // The taps as a kernel for cv::filter2D (a correlation), anchored at
  // offset 0; it reads the image around the region, replicated past its border.
  const std::vector<std::pair<cv::Point, float>> taps = LineTaps(line);
  cv::Point lo(0, 0), hi(0, 0);
  for (const auto& [at, weight] : taps) {
    lo = cv::Point(std::min(lo.x, at.x), std::min(lo.y, at.y));
    hi = cv::Point(std::max(hi.x, at.x), std::max(hi.y, at.y));
  }
  cv::Mat kernel = cv::Mat::zeros(hi.y - lo.y + 1, hi.x - lo.x + 1, CV_32FC1);
  for (const auto& [at, weight] : taps) kernel.at<float>(at.y - lo.y, at.x - lo.x) += weight;
  cv::filter2D(image(r), into, CV_32F, kernel, cv::Point(-lo.x, -lo.y), 0.0, cv::BORDER_REPLICATE);
}

cv::Mat BlurAlong(const cv::Mat& image, const Eigen::Vector2d& line, const std::vector<cv::Rect>& windows) {
  CHECK_EQ(image.type(), CV_32FC1);
  if (!(line.norm() >= 0.5)) return image;
  cv::Mat out = windows.empty() ? cv::Mat(image.size(), CV_32FC1) : image.clone();
  for (const cv::Rect& w : windows.empty() ? std::vector<cv::Rect>{cv::Rect(0, 0, image.cols, image.rows)} : windows) {
    BlurAlongInto(image, line, w, &out);
  }
  return out;
}

}  // namespace facetrack
