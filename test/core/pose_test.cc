#include <facetrack/test/catch.h>  // First: see the header.

#include <facetrack/core/pose.h>
#include <facetrack/test/gradient_check.h>

#include <ceres/ceres.h>

#include <cmath>
#include <memory>

using facetrack::Pose;
using facetrack::ProjectWeakPerspective;

namespace {

using facetrack::kPi;
constexpr double kDeg = facetrack::kRadiansPerDegree;  // 10 * kDeg: ten degrees.

Eigen::Vector2d Project(double rx, double ry, double rz, const Eigen::Vector3d& g) {
  return ProjectWeakPerspective(Pose(rx, ry, rz, 100.0, 320.0, 240.0), g);
}

struct ProjectionResidual {
  explicit ProjectionResidual(const Eigen::Vector3d& g) : g_(g) {}
  template <typename T>
  bool operator()(const T* const pose, T* residual) const {
    const Eigen::Matrix<T, 2, 1> p = ProjectWeakPerspective(pose, Eigen::Matrix<T, 3, 1>(g_.cast<T>()));
    residual[0] = p.x();
    residual[1] = p.y();
    return true;
  }
  Eigen::Vector3d g_;
};

}  // namespace

TEST_CASE("Projection at the identity rotation: u = tx + s x, v = ty - s y", "[core][pose]") {
  const Eigen::Vector2d p = Project(0, 0, 0, {0.1, 0.2, 0.3});
  CHECK(p.x() == Approx(330.0));
  CHECK(p.y() == Approx(220.0));
  // The model origin lands on (tx, ty).
  CHECK(Project(0.3, -0.2, 0.1, Eigen::Vector3d::Zero()).isApprox(Eigen::Vector2d(320, 240)));
}

TEST_CASE("Each rotation axis and sign turns the head as the conventions say", "[core][pose]") {
  const Eigen::Vector3d nose(0, 0, 1), top(0, 1, 0), left(1, 0, 0);
  // rx > 0: the top of the head comes toward the camera, the nose points down the image.
  CHECK(facetrack::RotationMatrix(30 * kDeg, 0.0, 0.0).row(2).dot(top) > 0.0);
  CHECK(Project(90 * kDeg, 0, 0, nose).isApprox(Eigen::Vector2d(320, 340)));
  CHECK(Project(-90 * kDeg, 0, 0, nose).isApprox(Eigen::Vector2d(320, 140)));
  // ry > 0: the nose turns toward the image right.
  CHECK(Project(0, 90 * kDeg, 0, nose).isApprox(Eigen::Vector2d(420, 240)));
  CHECK(Project(0, -90 * kDeg, 0, nose).isApprox(Eigen::Vector2d(220, 240)));
  // rz > 0: counter-clockwise in the image, the subject's left (image right) goes up.
  CHECK(Project(0, 0, 90 * kDeg, left).isApprox(Eigen::Vector2d(320, 140)));
  CHECK(Project(0, 0, -90 * kDeg, left).isApprox(Eigen::Vector2d(320, 340)));
  // 30 degrees about x, by hand: y' = 0.2 cos 30 - 0.3 sin 30.
  const Eigen::Vector2d p = Project(30 * kDeg, 0, 0, {0.1, 0.2, 0.3});
  CHECK(p.x() == Approx(330.0));
  CHECK(p.y() == Approx(240.0 - 100.0 * (0.2 * std::cos(30 * kDeg) - 0.3 * std::sin(30 * kDeg))));
  // 30 degrees about y: x' = 0.1 cos 30 + 0.3 sin 30.
  CHECK(Project(0, 30 * kDeg, 0, {0.1, 0.2, 0.3}).x() ==
        Approx(320.0 + 100.0 * (0.1 * std::cos(30 * kDeg) + 0.3 * std::sin(30 * kDeg))));
}

TEST_CASE("R = Rx Ry Rz: the order of the rotations", "[core][pose]") {
  const double a = 0.3, b = -0.5, c = 0.7;
  const Eigen::Matrix3d rx = facetrack::RotationMatrix(a, 0.0, 0.0);
  const Eigen::Matrix3d ry = facetrack::RotationMatrix(0.0, b, 0.0);
  const Eigen::Matrix3d rz = facetrack::RotationMatrix(0.0, 0.0, c);
  CHECK(facetrack::RotationMatrix(a, b, c).isApprox(rx * ry * rz, 1e-14));
  Eigen::Matrix3d rx_hand;
  rx_hand << 1, 0, 0, 0, std::cos(a), -std::sin(a), 0, std::sin(a), std::cos(a);
  CHECK(rx.isApprox(rx_hand, 1e-14));
}

TEST_CASE("EulerAnglesFromRotation inverts RotationMatrix", "[core][pose]") {
  for (double rx : {-1.2, -0.3, 0.0, 0.4, 2.5}) {
    for (double ry : {-1.4, -0.2, 0.0, 0.7, 1.5}) {
      for (double rz : {-2.9, -0.1, 0.0, 0.6}) {
        const Eigen::Vector3d e = facetrack::EulerAnglesFromRotation(facetrack::RotationMatrix(rx, ry, rz));
        CHECK(facetrack::RotationMatrix(e[0], e[1], e[2]).isApprox(facetrack::RotationMatrix(rx, ry, rz), 1e-9));
        CHECK(e[1] == Approx(ry).margin(1e-9));
      }
    }
  }
  // Gimbal lock: still a rotation that matches.
  const Eigen::Matrix3d lock = facetrack::RotationMatrix(0.3, kPi / 2, 0.2);
  const Eigen::Vector3d e = facetrack::EulerAnglesFromRotation(lock);
  CHECK(facetrack::RotationMatrix(e[0], e[1], e[2]).isApprox(lock, 1e-9));
}

TEST_CASE("TrackedFrom turns a tracked pose from one placement to another", "[core][pose]") {
  // A placement rolled by 2 more degrees: the tracked roll too.
  const Pose rolled = facetrack::TrackedFrom(Pose(0.0, 0.0, 10.0 * kDeg, 120.0, 300.0, 250.0),
                                             Pose(0.0, 0.0, 5.0 * kDeg, 130.0, 320.0, 240.0),
                                             Pose(0.0, 0.0, 7.0 * kDeg, 130.0, 320.0, 240.0));
  CHECK(rolled.rx() == Approx(0.0).margin(1e-12));
  CHECK(rolled.ry() == Approx(0.0).margin(1e-12));
  CHECK(rolled.rz() == Approx(12.0 * kDeg).margin(1e-12));
  // Scale and position stay the tracked ones.
  CHECK(rolled.scale() == 120.0);
  CHECK(rolled.tx() == 300.0);
  CHECK(rolled.ty() == 250.0);
  // The pose at the placement becomes the other placement's rotation; a
  // head turned 20 degrees in yaw from a placement rolled 5 keeps that turn
  // from a placement tilted instead.
  const Pose from(0.0, 0.0, 5.0 * kDeg, 130.0, 320.0, 240.0);
  const Pose to(2.0 * kDeg, -3.0 * kDeg, 0.0, 120.0, 300.0, 250.0);
  const Pose at_placement = facetrack::TrackedFrom(from, from, to);
  for (int a = 0; a < 3; ++a) CHECK(at_placement.params[a] == Approx(to.params[a]).margin(1e-12));
  const Eigen::Vector3d e = facetrack::EulerAnglesFromRotation(facetrack::RotationMatrix(0.0, 20.0 * kDeg, 0.0) *
                                                               facetrack::RotationMatrix(0.0, 0.0, 5.0 * kDeg));
  const Pose turned = facetrack::TrackedFrom(Pose(e[0], e[1], e[2], 131.0, 330.0, 241.0), from, to);
  const Eigen::Matrix3d expected =
      facetrack::RotationMatrix(0.0, 20.0 * kDeg, 0.0) * facetrack::RotationMatrix(to.rx(), to.ry(), to.rz());
  CHECK((facetrack::RotationMatrix(turned.rx(), turned.ry(), turned.rz()) - expected).norm() < 1e-12);
}

TEST_CASE("The projection's autodiff Jacobian matches finite differences", "[core][pose]") {
  for (const Eigen::Vector3d& g : {Eigen::Vector3d(0.2, 0.3, 0.1), Eigen::Vector3d(-0.5, -0.4, -0.3)}) {
    std::unique_ptr<ceres::CostFunction> cost(
        new ceres::AutoDiffCostFunction<ProjectionResidual, 2, 6>(new ProjectionResidual(g)));
    const double pose[6] = {0.1, -0.2, 0.05, 150.0, 320.0, 240.0};  // generic, not a symmetric point
    std::string log;
    const bool agrees = facetrack::test::JacobiansAgree(cost.get(), {pose}, &log);
    INFO(log);
    CHECK(agrees);
  }
}
