#pragma once

#include <Eigen/Core>
#include <optional>
#include <vector>

namespace facetrack {

// A point on the model surface: a triangle and barycentric coordinates in it.
// Stored this way, not as a 3D point, so it follows the model when the
// animation or shape units deform it.
struct SurfacePoint {
  int triangle = -1;
  Eigen::Vector3d barycentric = Eigen::Vector3d::Zero();  // Weights of the triangle's 3 vertices, sum 1.

  // The 3D position on a shape (3 x N vertices) with these triangles.
  Eigen::Vector3d On(const Eigen::Matrix3Xd& shape, const std::vector<Eigen::Vector3i>& triangles) const {
    const Eigen::Vector3i& t = triangles[triangle];
    return barycentric[0] * shape.col(t[0]) + barycentric[1] * shape.col(t[1]) + barycentric[2] * shape.col(t[2]);
  }
};

// The frontal view of the model: its orthographic projection on the model's
// (x, y) plane. Intersect() is the thesis's `intersect` (eq. 39, 40): for a
// 2D point of that view, the model surface under it, or nothing. Where
// triangles overlap in the frontal view, the one nearest the viewer (largest
// z at that point) is taken, as a z-buffer would. Built once per shape (a few
// microseconds); queries use a bucket grid over the triangles' bounding boxes.
class FrontalRaster {
 public:
  FrontalRaster(const Eigen::Matrix3Xd& shape, const std::vector<Eigen::Vector3i>& triangles);

  // eq. 40: the surface point under xy (model units), or nothing off the model.
  std::optional<SurfacePoint> Intersect(const Eigen::Vector2d& xy) const;

  // Bounding box of the model in the frontal view.
  const Eigen::Vector2d& min_xy() const { return min_xy_; }
  const Eigen::Vector2d& max_xy() const { return max_xy_; }

 private:
  static constexpr int kBuckets = 32;
  const Eigen::Matrix3Xd shape_;
  const std::vector<Eigen::Vector3i> triangles_;
  Eigen::Vector2d min_xy_;
  Eigen::Vector2d max_xy_;
  Eigen::Vector2d bucket_size_;
  std::vector<std::vector<int>> buckets_;  // kBuckets * kBuckets, row-major, triangle indices.
};

// A regular grid laid over a rectangle of the frontal view (thesis eq. 37, 38)
// and intersected with the model (eq. 39). Cell (c, r) has its centre at
// x = x_min + (c + 0.5) * step_x, y = y_max - (r + 0.5) * step_y, so rows run
// downward as in an image. Cells off the model are absent.
struct SurfaceGrid {
  struct Cell {
    int col;
    int row;
    SurfacePoint point;
  };
  int cols = 0;
  int rows = 0;
  std::vector<Cell> cells;  // Row-major, only cells on the model.
  std::vector<int> index;   // cols * rows: position in `cells`, or -1 off the model.
};

// rect_min_xy is (x_min, y_min) and rect_max_xy is (x_max, y_max) of the
// rectangle in model units; cols x rows cells (both > 0, CHECKed), so
// step_x = (x_max - x_min) / cols as eq. 38's s_x = a_w / w.
SurfaceGrid MakeSurfaceGrid(const FrontalRaster& raster, const Eigen::Vector2d& rect_min_xy,
                            const Eigen::Vector2d& rect_max_xy, int cols, int rows);

// Per-triangle visibility under a rotation (back-face culling): a triangle is
// front-facing when the side of it that faces the viewer in the frontal view
// (the outside, since CANDIDE-3 is a face mask) is turned toward the camera,
// i.e. (R n) . (viewer - R c) and n.z have the same sign for its normal n and
// centre c. viewer is PoseCamera::Viewer(), homogeneous in the rotated frame:
// the default (0, 0, 1, 0) is weak perspective's direction, so the test is
// then (R n).z against n.z; a pinhole's centre makes it the test of the ray
// from the camera (a head beside the optical axis shows more of one side).
// This does not depend on the triangles' winding, which CANDIDE-3 does not keep consistent
// (148 of its triangles wind clockwise seen from the front, 36 the other way).
// Self-occlusion (the nose hiding a cheek) is not tested here.
std::vector<bool> FrontFacingTriangles(const Eigen::Matrix3Xd& shape, const std::vector<Eigen::Vector3i>& triangles,
                                       const Eigen::Matrix3d& rotation,
                                       const Eigen::Vector4d& viewer = Eigen::Vector4d(0.0, 0.0, 1.0, 0.0));

// Per-vertex visibility: a vertex is visible when at least one front-facing
// triangle uses it.
std::vector<bool> VisibleVertices(int num_vertices, const std::vector<Eigen::Vector3i>& triangles,
                                  const std::vector<bool>& front_facing);

}  // namespace facetrack
