#include <facetrack/core/camera.h>

#include <cmath>
#include <sstream>

#include <glog/logging.h>

#include <facetrack/core/option_check.h>

namespace facetrack {

std::string Camera::Describe() const {
  if (!pinhole()) return "weak perspective";
  std::ostringstream out;
  out.precision(1);
  out << std::fixed << "pinhole fx=" << fx << " fy=" << fy << " cx=" << cx << " cy=" << cy;
  return out.str();
}

CameraFramePose ToCameraFrame(const Pose& pose, const Camera& camera) {
  CHECK(camera.pinhole()) << "a camera frame needs a pinhole camera";
  const Eigen::Matrix3d flip = Eigen::Vector3d(1.0, -1.0, -1.0).asDiagonal();
  CameraFramePose out;
  out.rotation = flip * RotationMatrix(pose.rx(), pose.ry(), pose.rz()) * flip;
  const double s = pose.scale();
  out.translation = Eigen::Vector3d((pose.tx() - camera.cx) / s, (pose.ty() - camera.cy) * camera.fx / (camera.fy * s),
                                    camera.fx / s);
  return out;
}

Camera CameraOptions::Resolve(int width, int height) const {
  if (model == Camera::Model::kWeakPerspective) return Camera::WeakPerspective();
  const double f_x = fx > 0.0 ? fx : focal_prior * width;
  const double f_y = fy > 0.0 ? fy : f_x;
  return Camera::Pinhole(f_x, f_y, cx >= 0.0 ? cx : 0.5 * (width - 1), cy >= 0.0 ? cy : 0.5 * (height - 1));
}

bool CameraOptions::Check(std::string* error) const {
  OptionCheck check("camera", error);
  for (const auto& [name, f] : {std::pair{"fx", fx}, std::pair{"fy", fy}}) {
    check.That(f == 0.0 || (f >= 50.0 && f <= 1e5),
               std::string(name) + " must be 0 (from the frame size) or in 50..100000 pixels, got " + OptionValue(f));
  }
  return check
      .That(std::isfinite(cx) && std::isfinite(cy) && cx <= 1e5 && cy <= 1e5,
            "principal point must be < 0 (the frame's centre) or in 0..100000 pixels, got (" + OptionValue(cx) + ", " +
                OptionValue(cy) + ")")
      .InRange("focal_prior", focal_prior, 0.2, 5.0)
      .ok();
}

}  // namespace facetrack
