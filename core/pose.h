#pragma once

#include <Eigen/Core>
#include <algorithm>
#include <array>
#include <cmath>

namespace facetrack {

// Angles: the pose's rotations are in radians; these convert.
constexpr double kPi = 3.14159265358979323846;
constexpr double kRadiansPerDegree = kPi / 180.0;  // degrees * this = radians.
constexpr double kDegreesPerRadian = 180.0 / kPi;  // radians * this = degrees.

// The head pose a = [rx, ry, rz, s, tx, ty] of thesis eq. 3, 4 and 6, as
// docs/conventions.md defines it: rotations in radians about the model axes,
// s in pixels per model unit, (tx, ty) the pixel where the model origin lands.
// Stored as one contiguous block so that it is a Ceres parameter block as is.
struct Pose {
  enum Index { kRx = 0, kRy = 1, kRz = 2, kScale = 3, kTx = 4, kTy = 5, kSize = 6 };
  std::array<double, kSize> params = {0.0, 0.0, 0.0, 1.0, 0.0, 0.0};

  Pose() = default;
  Pose(double rx, double ry, double rz, double s, double tx, double ty) : params{rx, ry, rz, s, tx, ty} {}
  static Pose FromArray(const double* a) { return Pose(a[0], a[1], a[2], a[3], a[4], a[5]); }

  double* data() { return params.data(); }
  const double* data() const { return params.data(); }
  double rx() const { return params[kRx]; }
  double ry() const { return params[kRy]; }
  double rz() const { return params[kRz]; }
  double scale() const { return params[kScale]; }
  double tx() const { return params[kTx]; }
  double ty() const { return params[kTy]; }
};

// R = Rx(rx) * Ry(ry) * Rz(rz) (thesis eq. 3; matrices in docs/conventions.md).
template <typename T>
Eigen::Matrix<T, 3, 3> RotationMatrix(const T& rx, const T& ry, const T& rz) {
  using std::cos;
  using std::sin;
  const T cx = cos(rx), sx = sin(rx);
  const T cy = cos(ry), sy = sin(ry);
  const T cz = cos(rz), sz = sin(rz);
  Eigen::Matrix<T, 3, 3> r;
  // Rx * Ry * Rz multiplied out.
  r(0, 0) = cy * cz;
  r(0, 1) = -cy * sz;
  r(0, 2) = sy;
  r(1, 0) = cx * sz + sx * sy * cz;
  r(1, 1) = cx * cz - sx * sy * sz;
  r(1, 2) = -sx * cy;
  r(2, 0) = sx * sz - cx * sy * cz;
  r(2, 1) = sx * cz + cx * sy * sz;
  r(2, 2) = cx * cy;
  return r;
}

// The angles (rx, ry, rz) with RotationMatrix(rx, ry, rz) == r, ry in
// [-pi/2, pi/2]. At ry = +-pi/2 (gimbal lock) rz is taken as 0.
inline Eigen::Vector3d EulerAnglesFromRotation(const Eigen::Matrix3d& r) {
  const double sy = std::max(-1.0, std::min(1.0, r(0, 2)));
  const double ry = std::asin(sy);
  if (std::abs(sy) > 1.0 - 1e-12) {
    // R = Rx(rx) Ry(+-pi/2) Rz(rz) depends on rx +- rz only; put it all in rx.
    return Eigen::Vector3d(std::atan2(r(2, 1), r(1, 1)), ry, 0.0);
  }
  return Eigen::Vector3d(std::atan2(-r(1, 2), r(2, 2)), ry, std::atan2(-r(0, 1), r(0, 0)));
}

// A pose tracked from one placement (`from`) as it would have been tracked
// from another (`to`): the tracker follows the head's motion from the
// placement's rotation, so the rotation R becomes R * R_from^T * R_to (a
// placement rolled by d: rz + d); scale and position are kept.
inline Pose TrackedFrom(const Pose& tracked, const Pose& from, const Pose& to) {
  const Eigen::Matrix3d r = RotationMatrix(tracked.rx(), tracked.ry(), tracked.rz()) *
                            RotationMatrix(from.rx(), from.ry(), from.rz()).transpose() *
                            RotationMatrix(to.rx(), to.ry(), to.rz());
  const Eigen::Vector3d e = EulerAnglesFromRotation(r);
  return Pose(e[0], e[1], e[2], tracked.scale(), tracked.tx(), tracked.ty());
}

// Pixel (u, v) of model point g under pose (a 6-array as Pose::params)
// through the weak perspective of docs/conventions.md (eq. 4, 6, 19):
// X = R * g, u = tx + s * X.x, v = ty - s * X.y. core/camera.h has the
// pinhole camera beside it.
template <typename T>
Eigen::Matrix<T, 2, 1> ProjectWeakPerspective(const T* pose, const Eigen::Matrix<T, 3, 1>& g) {
  const Eigen::Matrix<T, 3, 1> x = RotationMatrix(pose[Pose::kRx], pose[Pose::kRy], pose[Pose::kRz]) * g;
  return Eigen::Matrix<T, 2, 1>(pose[Pose::kTx] + pose[Pose::kScale] * x.x(),
                                pose[Pose::kTy] - pose[Pose::kScale] * x.y());
}

inline Eigen::Vector2d ProjectWeakPerspective(const Pose& pose, const Eigen::Vector3d& g) {
  return ProjectWeakPerspective(pose.data(), g);
}

}  // namespace facetrack
