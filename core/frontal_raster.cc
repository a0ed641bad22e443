#include <facetrack/core/frontal_raster.h>

#include <glog/logging.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <limits>

namespace facetrack {
namespace {

// Barycentric coordinates of p in the 2D triangle (a, b, c); false when the
// triangle is degenerate in 2D.
bool Barycentric(const Eigen::Vector2d& p, const Eigen::Vector2d& a, const Eigen::Vector2d& b, const Eigen::Vector2d& c,
                 Eigen::Vector3d* w) {
  const Eigen::Vector2d v0 = b - a, v1 = c - a, v2 = p - a;
  const double det = v0.x() * v1.y() - v1.x() * v0.y();
  if (std::abs(det) < 1e-14) return false;
  const double wb = (v2.x() * v1.y() - v1.x() * v2.y()) / det;
  const double wc = (v0.x() * v2.y() - v2.x() * v0.y()) / det;
  *w = Eigen::Vector3d(1.0 - wb - wc, wb, wc);
  return true;
}

}  // namespace

FrontalRaster::FrontalRaster(const Eigen::Matrix3Xd& shape, const std::vector<Eigen::Vector3i>& triangles)
    : shape_(shape), triangles_(triangles) {
  CHECK_GT(shape.cols(), 0);
  min_xy_ = shape.topRows<2>().rowwise().minCoeff();
  max_xy_ = shape.topRows<2>().rowwise().maxCoeff();
  bucket_size_ = ((max_xy_ - min_xy_) / kBuckets).cwiseMax(1e-9);
  buckets_.assign(kBuckets * kBuckets, {});
  for (size_t t = 0; t < triangles_.size(); ++t) {
    Eigen::Vector2d lo(std::numeric_limits<double>::max(), std::numeric_limits<double>::max());
    Eigen::Vector2d hi = -lo;
    for (int k = 0; k < 3; ++k) {
      const Eigen::Vector2d p = shape_.col(triangles_[t][k]).head<2>();
      lo = lo.cwiseMin(p);
      hi = hi.cwiseMax(p);
    }
    const int c0 = std::clamp(static_cast<int>((lo.x() - min_xy_.x()) / bucket_size_.x()), 0, kBuckets - 1);
    const int c1 = std::clamp(static_cast<int>((hi.x() - min_xy_.x()) / bucket_size_.x()), 0, kBuckets - 1);
    const int r0 = std::clamp(static_cast<int>((lo.y() - min_xy_.y()) / bucket_size_.y()), 0, kBuckets - 1);
    const int r1 = std::clamp(static_cast<int>((hi.y() - min_xy_.y()) / bucket_size_.y()), 0, kBuckets - 1);
    for (int r = r0; r <= r1; ++r) {
      for (int c = c0; c <= c1; ++c) buckets_[r * kBuckets + c].push_back(static_cast<int>(t));
    }
  }
}

std::optional<SurfacePoint> FrontalRaster::Intersect(const Eigen::Vector2d& xy) const {
  if (!(xy.x() >= min_xy_.x() && xy.x() <= max_xy_.x() && xy.y() >= min_xy_.y() && xy.y() <= max_xy_.y())) {
    return std::nullopt;
  }
  const int c = std::clamp(static_cast<int>((xy.x() - min_xy_.x()) / bucket_size_.x()), 0, kBuckets - 1);
  const int r = std::clamp(static_cast<int>((xy.y() - min_xy_.y()) / bucket_size_.y()), 0, kBuckets - 1);
  constexpr double kEdgeTolerance = 1e-12;  // Points on a shared edge belong to one of its triangles.
  std::optional<SurfacePoint> best;
  double best_z = -std::numeric_limits<double>::infinity();
  for (int t : buckets_[r * kBuckets + c]) {
    const Eigen::Vector3i& tri = triangles_[t];
    Eigen::Vector3d w;
    if (!Barycentric(xy, shape_.col(tri[0]).head<2>(), shape_.col(tri[1]).head<2>(), shape_.col(tri[2]).head<2>(),
                     &w)) {
      continue;
    }
    if (w.minCoeff() < -kEdgeTolerance) continue;
    const double z = w[0] * shape_(2, tri[0]) + w[1] * shape_(2, tri[1]) + w[2] * shape_(2, tri[2]);
    if (z > best_z) {
      best_z = z;
      best = SurfacePoint{t, w};
    }
  }
  return best;
}

SurfaceGrid MakeSurfaceGrid(const FrontalRaster& raster, const Eigen::Vector2d& rect_min_xy,
                            const Eigen::Vector2d& rect_max_xy, int cols, int rows) {
  CHECK_GT(cols, 0);
  CHECK_GT(rows, 0);
  SurfaceGrid grid;
  grid.cols = cols;
  grid.rows = rows;
  grid.index.assign(static_cast<size_t>(cols) * rows, -1);
  // At most a cell per grid point: reserved once, so that no push_back below
  // reallocates (growing it, with its page faults, took about three times the
  // intersections' own time on the 100 x 60 mouth, docs/performance.md).
  grid.cells.reserve(static_cast<size_t>(cols) * rows);
  const double step_x = (rect_max_xy.x() - rect_min_xy.x()) / cols;  // eq. 38
  const double step_y = (rect_max_xy.y() - rect_min_xy.y()) / rows;
  for (int r = 0; r < rows; ++r) {
    for (int c = 0; c < cols; ++c) {
      // eq. 37: the grid point in the frontal view.
      const Eigen::Vector2d xy(rect_min_xy.x() + (c + 0.5) * step_x, rect_max_xy.y() - (r + 0.5) * step_y);
      const std::optional<SurfacePoint> hit = raster.Intersect(xy);  // eq. 39
      if (!hit) continue;
      grid.index[static_cast<size_t>(r) * cols + c] = static_cast<int>(grid.cells.size());
      grid.cells.push_back({c, r, *hit});
    }
  }
  return grid;
}

std::vector<bool> FrontFacingTriangles(const Eigen::Matrix3Xd& shape, const std::vector<Eigen::Vector3i>& triangles,
                                       const Eigen::Matrix3d& rotation, const Eigen::Vector4d& viewer) {
  std::vector<bool> front(triangles.size(), false);
  for (size_t t = 0; t < triangles.size(); ++t) {
    const Eigen::Vector3d a = shape.col(triangles[t][0]);
    const Eigen::Vector3d ab = shape.col(triangles[t][1]) - a;
    const Eigen::Vector3d ac = shape.col(triangles[t][2]) - a;
    const Eigen::Vector3d normal = ab.cross(ac);
    // The side of the triangle that faces the viewer in the frontal view is
    // its outside (the model is a face mask), whatever its winding.
    const Eigen::Vector3d centre = rotation * (a + (ab + ac) / 3.0);
    const Eigen::Vector3d to_viewer = viewer.head<3>() - viewer.w() * centre;
    front[t] = (rotation * normal).dot(to_viewer) * normal.z() > 0.0;
  }
  return front;
}

std::vector<bool> VisibleVertices(int num_vertices, const std::vector<Eigen::Vector3i>& triangles,
                                  const std::vector<bool>& front_facing) {
  CHECK_EQ(triangles.size(), front_facing.size());
  std::vector<bool> visible(num_vertices, false);
  for (size_t t = 0; t < triangles.size(); ++t) {
    if (!front_facing[t]) continue;
    for (int k = 0; k < 3; ++k) visible[triangles[t][k]] = true;
  }
  return visible;
}

}  // namespace facetrack
