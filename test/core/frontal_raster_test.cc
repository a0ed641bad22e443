#include <facetrack/test/catch.h>  // First: see the header.

#include <facetrack/core/frontal_raster.h>

#include <Eigen/Geometry>

#include <facetrack/core/pose.h>
#include <facetrack/test/core/test_data.h>

using facetrack::test::Candide;

TEST_CASE("A grid point's barycentric reconstruction lies on its triangle", "[core][raster]") {
  const facetrack::CandideModel& m = Candide();
  const facetrack::FrontalRaster raster(m.vertices, m.triangles);
  const Eigen::Vector2d lo(-0.6, -0.9), hi(0.6, 1.0);
  const facetrack::SurfaceGrid grid = facetrack::MakeSurfaceGrid(raster, lo, hi, 30, 40);
  REQUIRE(grid.index.size() == 30u * 40u);
  // The model covers most of that rectangle, not all of it.
  CHECK(grid.cells.size() > 600u);
  CHECK(grid.cells.size() < 1200u);
  for (const auto& cell : grid.cells) {
    const Eigen::Vector3d& w = cell.point.barycentric;
    CHECK(w.sum() == Approx(1.0));
    CHECK(w.minCoeff() >= -1e-9);
    // The 3D point projects, in the frontal view, onto its grid position (eq. 37, 39).
    const Eigen::Vector3d p = cell.point.On(m.vertices, m.triangles);
    const Eigen::Vector2d xy(lo.x() + (cell.col + 0.5) * 0.04, hi.y() - (cell.row + 0.5) * 0.0475);
    CHECK((p.head<2>() - xy).norm() < 1e-9);
    CHECK(grid.index[cell.row * 30 + cell.col] >= 0);
  }
}

TEST_CASE("Intersect finds nothing off the model and the front surface on it", "[core][raster]") {
  const facetrack::CandideModel& m = Candide();
  const facetrack::FrontalRaster raster(m.vertices, m.triangles);
  CHECK_FALSE(raster.Intersect({5.0, 0.0}).has_value());
  CHECK_FALSE(raster.Intersect({0.0, -3.0}).has_value());
  // The nose tip (vertex 5) is on the model, at its own depth.
  const auto tip = raster.Intersect(m.vertices.col(5).head<2>());
  REQUIRE(tip.has_value());
  CHECK(tip->On(m.vertices, m.triangles).z() == Approx(m.vertices(2, 5)).margin(1e-9));
  // A surface point follows the model when a unit deforms it.
  Eigen::VectorXd sigma = Eigen::VectorXd::Zero(m.shape_units.size());
  Eigen::VectorXd alpha = Eigen::VectorXd::Zero(m.animation_units.size());
  const auto chin = raster.Intersect(Eigen::Vector2d(0.0, -0.8));
  REQUIRE(chin.has_value());
  alpha[m.FindAnimationUnit("jaw_drop")] = 1.0;
  const Eigen::Matrix3Xd open = m.Deform(sigma, alpha);
  CHECK(chin->On(open, m.triangles).y() < -0.85);
}

TEST_CASE("A triangle faces the camera until its outside turns past 90 degrees from the line of sight",
          "[core][raster]") {
  const facetrack::CandideModel& m = Candide();
  for (int t = 0; t < m.NumTriangles(); ++t) {
    const Eigen::Vector3i& tri = m.triangles[t];
    Eigen::Vector3d outside =
        (m.vertices.col(tri[1]) - m.vertices.col(tri[0])).cross(m.vertices.col(tri[2]) - m.vertices.col(tri[0]));
    if (outside.z() < 0.0) outside = -outside;  // The mask's outside faces the frontal camera.
    outside.normalize();
    const Eigen::Vector3d z = Eigen::Vector3d::UnitZ();
    const Eigen::Vector3d axis = z.cross(outside).norm() > 1e-6 ? z.cross(outside).normalized() : Eigen::Vector3d::UnitX();
    const double angle = std::acos(std::clamp(outside.z(), -1.0, 1.0));
    INFO("triangle " << t << ", " << angle * facetrack::kDegreesPerRadian << " deg from the line of sight");
    for (double to_deg : {80.0, 100.0}) {
      // Turned about the axis that takes the outside away from the camera, to to_deg from it.
      const Eigen::Matrix3d turn(Eigen::AngleAxisd(to_deg * facetrack::kRadiansPerDegree - angle, axis));
      const std::vector<bool> front = facetrack::FrontFacingTriangles(m.vertices, m.triangles, turn);
      CHECK(front[t] == (to_deg < 90.0));
    }
  }
}

TEST_CASE("A face turned 90 degrees hides its far side", "[core][raster]") {
  const facetrack::CandideModel& m = Candide();
  using facetrack::kPi;
  for (double sign : {1.0, -1.0}) {
    // ry = +90 degrees turns the nose to the image right: the subject's left (x > 0) goes away.
    const Eigen::Matrix3d r = facetrack::RotationMatrix(0.0, sign * kPi / 2, 0.0);
    const std::vector<bool> front = facetrack::FrontFacingTriangles(m.vertices, m.triangles, r);
    int far_hidden = 0, far_total = 0, near_visible = 0, near_total = 0;
    for (int t = 0; t < m.NumTriangles(); ++t) {
      const Eigen::Vector3i& tri = m.triangles[t];
      const double x = sign * (m.vertices(0, tri[0]) + m.vertices(0, tri[1]) + m.vertices(0, tri[2])) / 3.0;
      // Beyond the eye (x > 0.35): the eye socket's triangles that face the
      // nose are not back-facing at 90 degrees, only hidden by the nose.
      if (x > 0.35) {
        ++far_total;
        far_hidden += !front[t];
      } else if (x < -0.35) {
        ++near_total;
        near_visible += front[t];
      }
    }
    INFO("sign " << sign);
    CHECK(far_total > 15);
    CHECK(far_hidden == far_total);
    CHECK(near_visible > near_total * 3 / 4);
    const std::vector<bool> visible = facetrack::VisibleVertices(m.NumVertices(), m.triangles, front);
    // Vertex 29 (x = +0.61, the left temple) and 62 (x = -0.61, the right one).
    CHECK(visible[sign > 0 ? 29 : 62] == false);
    CHECK(visible[sign > 0 ? 62 : 29] == true);
  }
}
