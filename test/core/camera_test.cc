#include <facetrack/test/catch.h>  // First: see the header.

#include <facetrack/core/camera.h>

#include <cmath>
#include <random>
#include <string>
#include <vector>

#include <opencv2/calib3d.hpp>
#include <opencv2/core/eigen.hpp>

#include <facetrack/core/frontal_raster.h>

using facetrack::Camera;
using facetrack::CameraOptions;
using facetrack::Pose;
using facetrack::PoseCamera;

namespace {

constexpr double kDeg = facetrack::kRadiansPerDegree;  // 10 * kDeg: ten degrees.

}  // namespace

TEST_CASE("The pinhole projection agrees with cv::projectPoints for the same R, T and K", "[core][camera]") {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> angle(-0.6, 0.6), scale(60.0, 250.0), u(-100.0, 740.0), v(-80.0, 560.0);
  std::uniform_real_distribution<double> focal(300.0, 1500.0), aspect(0.9, 1.1), centre(-40.0, 40.0),
      point(-0.8, 0.8);
  double worst_px = 0.0;
  for (int trial = 0; trial < 50; ++trial) {
    const double fx = focal(rng);
    const Camera camera = Camera::Pinhole(fx, fx * aspect(rng), 319.5 + centre(rng), 239.5 + centre(rng));
    const Pose pose(angle(rng), angle(rng), angle(rng), scale(rng), u(rng), v(rng));
    const facetrack::CameraFramePose in_camera = facetrack::ToCameraFrame(pose, camera);
    cv::Mat rotation, rvec, tvec;
    cv::eigen2cv(in_camera.rotation, rotation);
    cv::Rodrigues(rotation, rvec);
    cv::eigen2cv(in_camera.translation, tvec);
    const cv::Matx33d k(camera.fx, 0.0, camera.cx, 0.0, camera.fy, camera.cy, 0.0, 0.0, 1.0);
    std::vector<cv::Point3d> object;
    std::vector<Eigen::Vector3d> model;
    for (int i = 0; i < 20; ++i) {
      const Eigen::Vector3d g(point(rng), point(rng), 0.5 * point(rng));
      model.push_back(g);
      object.emplace_back(g.x(), -g.y(), -g.z());  // F g: the model's axes in OpenCV's.
    }
    std::vector<cv::Point2d> expected;
    cv::projectPoints(object, rvec, tvec, k, cv::noArray(), expected);
    const PoseCamera<double> view(pose.data(), camera);
    for (size_t i = 0; i < model.size(); ++i) {
      const Eigen::Vector2d found = view.Project(model[i]);
      worst_px = std::max(worst_px, (found - Eigen::Vector2d(expected[i].x, expected[i].y)).norm());
    }
  }
  INFO("worst difference " << worst_px << " px");
  CHECK(worst_px < 1e-8);
}

TEST_CASE("Under the pinhole the pose keeps its meaning: origin on (tx, ty), s pixels per unit there",
          "[core][camera]") {
  const Camera camera = Camera::Pinhole(600.0, 600.0, 319.5, 239.5);
  const Pose pose(0.0, 0.0, 0.0, 150.0, 450.0, 100.0);  // Well off the principal point.
  const PoseCamera<double> view(pose.data(), camera);
  CHECK(view.Project(Eigen::Vector3d::Zero()).isApprox(Eigen::Vector2d(450.0, 100.0)));
  // A small step in the plane of the origin, parallel to the image: s px per unit.
  const Eigen::Vector2d step = view.Project(Eigen::Vector3d(1e-4, 0.0, 0.0)) - view.Project(Eigen::Vector3d::Zero());
  CHECK(step.x() == Approx(150.0 * 1e-4).epsilon(1e-9));
  CHECK(std::abs(step.y()) < 1e-12);
  // Nearer the camera than the origin (z toward it) spreads out more: the
  // depth is D - z with D = fx / s = 4 units.
  const Eigen::Vector2d near = view.Project(Eigen::Vector3d(0.3, 0.0, 0.5));
  CHECK(near.x() == Approx(319.5 + 600.0 * ((450.0 - 319.5) / 150.0 + 0.3) / (4.0 - 0.5)));
}

TEST_CASE("Weak perspective is the conventions' projection, whatever the intrinsics", "[core][camera]") {
  const Pose pose(0.2, -0.3, 0.1, 150.0, 330.0, 250.0);
  const Eigen::Vector3d g(0.3, -0.2, 0.15);
  const Eigen::Vector2d weak = PoseCamera<double>(pose.data(), Camera::WeakPerspective()).Project(g);
  CHECK(weak.isApprox(facetrack::ProjectWeakPerspective(pose, g)));
  // A distant pinhole tends to it.
  const Eigen::Vector2d far = PoseCamera<double>(pose.data(), Camera::Pinhole(1e5, 1e5, 330.0, 250.0)).Project(g);
  CHECK((far - weak).norm() < 0.05);
}

TEST_CASE("The camera frame's rotation and translation on hand cases of each axis and sign", "[core][camera]") {
  const Camera camera = Camera::Pinhole(500.0, 500.0, 320.0, 240.0);
  // Frontal and centred: no rotation, the head fx / s units in front.
  facetrack::CameraFramePose c = facetrack::ToCameraFrame(Pose(0, 0, 0, 100.0, 320.0, 240.0), camera);
  CHECK(c.rotation.isApprox(Eigen::Matrix3d::Identity()));
  CHECK(c.translation.isApprox(Eigen::Vector3d(0.0, 0.0, 5.0)));
  // Right of and below the centre in the image: +x and +y (y down) in OpenCV's frame.
  c = facetrack::ToCameraFrame(Pose(0, 0, 0, 100.0, 420.0, 290.0), camera);
  CHECK(c.translation.isApprox(Eigen::Vector3d(1.0, 0.5, 5.0)));
  // Each angle: OpenCV's Euler angles (R = Rx Ry Rz, as OpenFace's) are (rx, -ry, -rz).
  for (int axis = 0; axis < 3; ++axis) {
    for (double sign : {-1.0, 1.0}) {
      Pose pose(0, 0, 0, 100.0, 320.0, 240.0);
      pose.params[axis] = sign * 20 * kDeg;
      const Eigen::Vector3d euler = facetrack::EulerAnglesFromRotation(facetrack::ToCameraFrame(pose, camera).rotation);
      Eigen::Vector3d expected = Eigen::Vector3d::Zero();
      expected[axis] = (axis == 0 ? 1.0 : -1.0) * sign * 20 * kDeg;
      INFO("axis " << axis << " sign " << sign << ": " << euler.transpose());
      CHECK(euler.isApprox(expected, 1e-12));
    }
  }
  // Looking down (rx > 0: the top of the head toward the camera) moves the
  // forehead toward the camera: smaller z in OpenCV's frame.
  const facetrack::CameraFramePose down = facetrack::ToCameraFrame(Pose(0.3, 0, 0, 100.0, 320.0, 240.0), camera);
  const Eigen::Vector3d forehead = down.rotation * Eigen::Vector3d(0.0, -1.0, 0.0) + down.translation;  // F (0, 1, 0)
  CHECK(forehead.z() < 5.0);
  // Turning the nose to the image right (ry > 0) moves the nose tip right.
  const facetrack::CameraFramePose turned = facetrack::ToCameraFrame(Pose(0, 0.3, 0, 100.0, 320.0, 240.0), camera);
  const Eigen::Vector3d nose = turned.rotation * Eigen::Vector3d(0.0, 0.0, -0.2) + turned.translation;  // F (0, 0, 0.2)
  CHECK(nose.x() > 0.0);
}

TEST_CASE("A pinhole sees the side of a head beside its optical axis", "[core][camera]") {
  // A patch facing +x on the model's right of the nose (normal along x):
  // weak perspective sees it edge-on at no rotation, and tilted 5 degrees
  // away it is hidden; a pinhole with the head far to the image left is on
  // the patch's side (+x) of the head and sees it.
  Eigen::Matrix3Xd shape(3, 3);
  shape.col(0) = Eigen::Vector3d(0.0, 0.0, 0.0);
  shape.col(1) = Eigen::Vector3d(0.0, 0.1, 0.0);
  shape.col(2) = Eigen::Vector3d(0.0, 0.0, 0.1);
  // Its normal is (+-1, 0, 0) with n.z = 0: tip it slightly toward +z so
  // that its outside is defined, as the outside of a face mask's triangle.
  shape.col(2).x() = -0.002;
  const std::vector<Eigen::Vector3i> triangle = {Eigen::Vector3i(0, 1, 2)};
  const Pose away(0.0, 5 * kDeg, 0.0, 150.0, 40.0, 240.0);
  const PoseCamera<double> weak(away.data(), Camera::WeakPerspective());
  const PoseCamera<double> pinhole(away.data(), Camera::Pinhole(500.0, 500.0, 319.5, 239.5));
  const bool weak_sees = facetrack::FrontFacingTriangles(shape, triangle, weak.rotation, weak.Viewer())[0];
  const bool pinhole_sees = facetrack::FrontFacingTriangles(shape, triangle, pinhole.rotation, pinhole.Viewer())[0];
  CHECK_FALSE(weak_sees);
  CHECK(pinhole_sees);
  // The default viewer is weak perspective's.
  CHECK(facetrack::FrontFacingTriangles(shape, triangle, weak.rotation)[0] == weak_sees);
}

TEST_CASE("CameraOptions resolve the intrinsics from the frame and refuse absurd ones by value", "[core][camera]") {
  CameraOptions options;
  Camera c = options.Resolve(640, 480);
  CHECK(c.pinhole());
  CHECK(c.fx == 640.0);
  CHECK(c.fy == 640.0);
  CHECK(c.cx == 319.5);
  CHECK(c.cy == 239.5);
  options.fx = 800.0;
  options.cy = 200.0;
  c = options.Resolve(640, 480);
  CHECK(c.fx == 800.0);
  CHECK(c.fy == 800.0);
  CHECK(c.cy == 200.0);
  options.model = Camera::Model::kWeakPerspective;
  CHECK_FALSE(options.Resolve(640, 480).pinhole());

  std::string error;
  CHECK(CameraOptions().Check(&error));
  options = CameraOptions();
  options.fx = 20.0;
  CHECK_FALSE(options.Check(&error));
  CHECK(error.find("fx") != std::string::npos);
  CHECK(error.find("got 20") != std::string::npos);
  options = CameraOptions();
  options.focal_prior = 0.0;
  CHECK_FALSE(options.Check(&error));
  CHECK(error.find("focal_prior") != std::string::npos);
  options = CameraOptions();
  options.cx = std::nan("");
  CHECK_FALSE(options.Check(&error));
  CHECK(error.find("principal point") != std::string::npos);
}
