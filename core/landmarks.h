#pragma once

#include <Eigen/Core>
#include <array>
#include <vector>

#include <facetrack/core/camera.h>
#include <facetrack/core/frontal_raster.h>

namespace facetrack {

// The 68-point iBUG / 300-W landmark scheme (0-based: 0-16 jaw from the
// subject's right, 17-26 eyebrows, 27-35 nose, 36-47 eyes, 48-67 lips) tied
// to CANDIDE-3 vertices. Each correspondence is one CANDIDE vertex and the
// mean of one or two landmarks (the eyelid middles average two). Only points
// whose place on the model is unambiguous are listed: the jaw line at the
// model's outline, eye and mouth corners, lip middles, brows, nose tip and
// nostrils. docs/landmarks.md explains the choices.
struct LandmarkCorrespondence {
  int vertex;                    // CANDIDE-3 vertex index.
  std::array<int, 2> landmarks;  // iBUG indices averaged; [1] == -1 for one.
};

const std::vector<LandmarkCorrespondence>& Ibug68ToCandide();

// The 68 iBUG landmarks as fixed points on the CANDIDE-3 surface, in iBUG
// order, each a triangle and barycentric weights, so that they follow the
// model's shape and animation (the --landmarks columns). Derived from
// annotated photos (docs/landmarks.md, "The 68 points on the surface"); the
// jaw line (0-16) lies on the model's outline.
const std::array<SurfacePoint, 68>& Ibug68SurfacePoints();

// The 68 points of Ibug68SurfacePoints() on a shape (3 x N vertices), seen
// through `view`: projected also where their triangle faces away.
std::vector<Eigen::Vector2d> ProjectIbug68(const Eigen::Matrix3Xd& shape, const std::vector<Eigen::Vector3i>& triangles,
                                           const PoseCamera<double>& view);

// The observation of a correspondence: the landmark or the mean of two.
inline Eigen::Vector2d CorrespondencePoint(const LandmarkCorrespondence& c, const std::vector<Eigen::Vector2d>& pts) {
  if (c.landmarks[1] < 0) return pts[c.landmarks[0]];
  return 0.5 * (pts[c.landmarks[0]] + pts[c.landmarks[1]]);
}

}  // namespace facetrack
