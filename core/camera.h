#pragma once

#include <Eigen/Core>
#include <string>

#include <facetrack/core/pose.h>

namespace facetrack {

// The camera every stage projects through (docs/camera.md).
//
// kWeakPerspective is the thesis's (eq. 4, 6, 19): u = tx + s * X.x,
// v = ty - s * X.y for X = R * g; the intrinsics are not used.
//
// kPinhole is a real lens with the principal point fixed in the image:
// focal lengths fx, fy and principal point (cx, cy), pixels, with the
// pixel convention of docs/conventions.md (the centre of the top-left pixel
// is (0, 0), so a centred principal point is ((W - 1) / 2, (H - 1) / 2)).
// The six pose numbers keep their meaning under it: the model origin lands
// on (tx, ty) and s is pixels per model unit (horizontally) at the origin's
// depth, which is therefore fx / s model units (PoseCamera below).
struct Camera {
  enum class Model { kWeakPerspective, kPinhole };
  Model model = Model::kWeakPerspective;
  double fx = 0.0, fy = 0.0, cx = 0.0, cy = 0.0;  // Pixels; used by kPinhole only.

  static Camera WeakPerspective() { return Camera(); }
  static Camera Pinhole(double fx, double fy, double cx, double cy) {
    Camera c;
    c.model = Model::kPinhole;
    c.fx = fx;
    c.fy = fy;
    c.cx = cx;
    c.cy = cy;
    return c;
  }
  bool pinhole() const { return model == Model::kPinhole; }
  // "weak perspective" or "pinhole fx=... fy=... cx=... cy=...", for logs.
  std::string Describe() const;
};

// How the Pipeline chooses its camera once it knows the frame size: the
// model, and intrinsics given or taken from the frame (docs/camera.md says
// why the prior is the frame width).
struct CameraOptions {
  Camera::Model model = Camera::Model::kPinhole;
  double fx = 0.0;            // Pixels; 0: focal_prior * the frame width. 0 or 50..100000.
  double fy = 0.0;            // Pixels; 0: as fx. 0 or 50..100000.
  double cx = -1.0;           // Pixels; < 0: the frame's centre, (width - 1) / 2.
  double cy = -1.0;           // Pixels; < 0: (height - 1) / 2.
  double focal_prior = 1.0;   // fx per pixel of frame width when fx is 0 (53 degrees across). 0.2..5.
  // The camera for frames of this size.
  Camera Resolve(int width, int height) const;
  bool Check(std::string* error) const;
};

// The camera of a pose, with the rotation and the pose's position in the
// camera computed once, for projecting many points (a Ceres functor makes one
// per evaluation, on Jets).
//
// Pinhole: in the camera frame of the model's axes (x right, y up, z toward
// the viewer), a point is X = R * g + t with t = ((tx - cx) / s,
// -(ty - cy) / (s * fy / fx), 0), and the camera centre is at (0, 0, D),
// D = fx / s. Its depth along the optical axis is D - X.z, so
//   u = cx + fx * X.x / (D - X.z),   v = cy - fy * X.y / (D - X.z),
// written below with q = 1 / (1 - X.z / D), X.z taken of R * g (t has no z):
//   u = cx + q * ((tx - cx) + s * (R g).x)
//   v = cy + q * ((ty - cy) - s * (fy / fx) * (R g).y).
// At g = 0, q = 1 and (u, v) = (tx, ty). Weak perspective is the limit
// D -> infinity with cx, cy dropping out: q = 1.
template <typename T>
struct PoseCamera {
  Eigen::Matrix<T, 3, 3> rotation;
  T scale;  // s, pixels per model unit along x at the origin's depth.
  T tx, ty;
  T px, py;                // The principal point (0 for weak perspective: it cancels).
  T inverse_distance;      // 1 / D = s / fx, model units^-1; 0 for weak perspective.
  T aspect;                // fy / fx; 1 for weak perspective.

  PoseCamera(const T* pose, const Camera& camera)
      : PoseCamera(pose, camera.pinhole() ? T(camera.cx) : T(0.0), camera.pinhole() ? T(camera.cy) : T(0.0),
                   camera.pinhole() ? pose[Pose::kScale] * T(1.0 / camera.fx) : T(0.0),
                   camera.pinhole() ? T(camera.fy / camera.fx) : T(1.0)) {}

  // The pinhole `camera` with its focal length fx replaced by `fx` (a
  // parameter of the focal estimate) and fy by fx * camera.fy / camera.fx.
  PoseCamera(const T* pose, const Camera& camera, const T& fx)
      : PoseCamera(pose, T(camera.cx), T(camera.cy), pose[Pose::kScale] / fx, T(camera.fy / camera.fx)) {}

  // The model point g rotated into the camera's axes (x right, y up, z
  // toward the viewer), model units, about the model origin: larger z is
  // nearer the camera under either model (the depth is D - z).
  Eigen::Matrix<T, 3, 1> Rotate(const Eigen::Matrix<T, 3, 1>& g) const { return rotation * g; }

  // Pixel (u, v) of the model point g.
  Eigen::Matrix<T, 2, 1> Project(const Eigen::Matrix<T, 3, 1>& g) const {
    const Eigen::Matrix<T, 3, 1> x = rotation * g;
    const T q = T(1.0) / (T(1.0) - x.z() * inverse_distance);
    return Eigen::Matrix<T, 2, 1>(px + q * ((tx - px) + scale * x.x()),
                                  py + q * ((ty - py) - scale * aspect * x.y()));
  }

  // The viewer, homogeneous, in the rotated frame of Rotate(): the camera
  // centre (t's opposite plus D along z, w = 1) for a pinhole, the direction
  // (0, 0, 1, 0) for weak perspective. A surface point p (rotated) with
  // rotated normal n faces the viewer where n . (viewer.xyz - viewer.w * p) > 0.
  // Written scaled by 1 / D, so that both models are one formula.
  Eigen::Matrix<T, 4, 1> Viewer() const {
    return Eigen::Matrix<T, 4, 1>((px - tx) / scale * inverse_distance,
                                  (ty - py) / (scale * aspect) * inverse_distance, T(1.0), inverse_distance);
  }

 private:
  PoseCamera(const T* pose, const T& principal_x, const T& principal_y, const T& inv_distance, const T& fy_over_fx)
      : rotation(RotationMatrix(pose[Pose::kRx], pose[Pose::kRy], pose[Pose::kRz])),
        scale(pose[Pose::kScale]),
        tx(pose[Pose::kTx]),
        ty(pose[Pose::kTy]),
        px(principal_x),
        py(principal_y),
        inverse_distance(inv_distance),
        aspect(fy_over_fx) {}
};

// The pose in OpenCV's camera frame (x right, y down, z forward: the frame
// of cv::projectPoints, cv::solvePnP and OpenFace), for a pinhole camera
// (CHECKed): the model point g is at rotation * (F g) + translation there,
// F = diag(1, -1, -1) taking the model's axes (y up, z toward the viewer) to
// OpenCV's, so that `rotation` is the identity for a face looking along the
// optical axis at the camera. Model units; docs/camera.md derives it.
struct CameraFramePose {
  Eigen::Matrix3d rotation;     // F * R * F, R of eq. 3.
  Eigen::Vector3d translation;  // The model origin: ((tx - cx) / s, (ty - cy) fx / (fy s), fx / s).
};
CameraFramePose ToCameraFrame(const Pose& pose, const Camera& camera);

// Millimetres per model unit, for the CSV's pose_T* columns: CANDIDE-3's eye
// centres are 0.6 model units apart, an adult's pupils 63 mm on average.
constexpr double kMillimetresPerModelUnit = 105.0;

}  // namespace facetrack
