#pragma once

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <opencv2/core.hpp>

namespace facetrack {

// Where Debian's libdlib-data installs the 68-point model (iBUG 300-W).
inline constexpr const char* kDefaultLandmarkModel = "/usr/share/dlib/shape_predictor_68_face_landmarks.dat";

// dlib's 68-point shape predictor (an ensemble of regression trees, Kazemi
// and Sullivan 2014) behind a small interface, so that no dlib header
// reaches a user of the library. Built only with FACETRACK_WITH_DLIB; the
// build without it has a stand-in whose Load() says so. Copies share the
// loaded model, which is read-only: Predict() may run on several threads.
class LandmarkDetector {
 public:
  // Whether this build has dlib.
  static bool Available();

  // Reads the model (about 0.7 s for the 100 MB file); false with a message
  // naming the path and the package to install.
  bool Load(const std::string& path, std::string* error);
  bool loaded() const { return model_ != nullptr; }

  // A Viola-Jones face box confirmed by dlib's own face detector (HOG and
  // a linear classifier, on the box's region reduced to about 100 px a
  // face): the predictor's box for that face, or nothing when the detector
  // finds no face there scoring at least min_score (not a face, or turned
  // too far; dlib's own threshold is 0). Needs loaded().
  std::optional<cv::Rect2d> Confirm(const cv::Mat& gray, const cv::Rect& face, double min_score) const;

  // The 68 iBUG points (0-based, image pixels) of the face in `box`, given
  // in the predictor's own convention (Confirm, LandmarkBoxFromPoints).
  // gray: 8-bit, one channel. Needs loaded().
  std::vector<Eigen::Vector2d> Predict(const cv::Mat& gray, const cv::Rect2d& box) const;

 private:
  struct Model;
  std::shared_ptr<const Model> model_;
};

// The box the predictor expects (the box of dlib's own face detector, on
// which it was trained) for 68 points of a face (the tracked mesh's), with
// the relation measured on the sample photos, videos and synthetic set
// (docs/placement.md).
cv::Rect2d LandmarkBoxFromPoints(const std::vector<Eigen::Vector2d>& points);

}  // namespace facetrack
