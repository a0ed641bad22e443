// The build without dlib (FACETRACK_WITH_DLIB=OFF): no predictor.
#include <glog/logging.h>

#include <facetrack/trackers/landmark_detector.h>

namespace facetrack {

struct LandmarkDetector::Model {};

bool LandmarkDetector::Available() { return false; }

bool LandmarkDetector::Load(const std::string& path, std::string* error) {
  *error = "this facetrack was built without dlib (FACETRACK_WITH_DLIB=OFF): no landmark placement; "
           "install libdlib-dev and libdlib-data and build again, or use --init=viola_jones";
  return false;
}

std::optional<cv::Rect2d> LandmarkDetector::Confirm(const cv::Mat& gray, const cv::Rect& face, double min_score) const {
  LOG(FATAL) << "LandmarkDetector::Confirm without a model";
  return std::nullopt;
}

std::vector<Eigen::Vector2d> LandmarkDetector::Predict(const cv::Mat& gray, const cv::Rect2d& box) const {
  LOG(FATAL) << "LandmarkDetector::Predict without a model";
  return {};
}

}  // namespace facetrack
