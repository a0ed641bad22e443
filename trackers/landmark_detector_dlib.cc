#include <dlib/image_processing/frontal_face_detector.h>
#include <dlib/image_processing/shape_predictor.h>
#include <dlib/opencv/cv_image.h>
#include <dlib/serialize.h>
#include <glog/logging.h>

#include <filesystem>

#include <opencv2/imgproc.hpp>

#include <facetrack/trackers/landmark_detector.h>

namespace facetrack {

struct LandmarkDetector::Model {
  dlib::shape_predictor predictor;
  // The detector the predictor was trained on. Running it changes its
  // scanner's buffers, so each call runs a copy and the model stays
  // read-only (shared between threads).
  dlib::frontal_face_detector detector = dlib::get_frontal_face_detector();
};

namespace {
// Confirm(): the face is searched on its region reduced so that it is about
// kConfirmFacePx wide (dlib's detector finds faces from 80 px), within
// kConfirmMargin of the box's size around it.
constexpr double kConfirmFacePx = 100.0;
constexpr double kConfirmMargin = 0.4;
}  // namespace

bool LandmarkDetector::Available() { return true; }

bool LandmarkDetector::Load(const std::string& path, std::string* error) {
  const std::string hint = " (Debian package libdlib-data, or --landmark_model=PATH)";
  if (!std::filesystem::is_regular_file(path)) {
    *error = path + ": no such landmark model file" + hint;
    return false;
  }
  auto model = std::make_shared<Model>();
  try {
    dlib::deserialize(path) >> model->predictor;
  } catch (const std::exception& e) {
    *error = path + ": not a dlib shape predictor: " + e.what() + hint;
    return false;
  }
  if (model->predictor.num_parts() != 68) {
    *error = path + ": a shape predictor of " + std::to_string(model->predictor.num_parts()) +
             " points, not the 68 of iBUG 300-W" + hint;
    return false;
  }
  model_ = std::move(model);
  return true;
}

std::optional<cv::Rect2d> LandmarkDetector::Confirm(const cv::Mat& gray, const cv::Rect& face, double min_score) const {
  CHECK(model_ != nullptr) << "LandmarkDetector::Confirm before Load";
  CHECK_EQ(gray.type(), CV_8UC1);
  const int margin = static_cast<int>(kConfirmMargin * face.width);
  const cv::Rect region =
      cv::Rect(face.x - margin, face.y - margin, face.width + 2 * margin, face.height + 2 * margin) &
      cv::Rect(0, 0, gray.cols, gray.rows);
  if (region.empty()) return std::nullopt;
  const double scale = std::min(1.0, kConfirmFacePx / face.width);
  cv::Mat small;
  cv::resize(gray(region), small, cv::Size(), scale, scale, cv::INTER_AREA);
  dlib::frontal_face_detector detector = model_->detector;
  std::vector<dlib::rect_detection> found;
  detector(dlib::cv_image<unsigned char>(small), found, min_score);
  // The best-scoring detection centred within half the box's width of its
  // centre (further is another face).
  const cv::Point2d centre((face.x + 0.5 * face.width - region.x) * scale, (face.y + 0.5 * face.height - region.y) * scale);
  const double reach = 0.5 * face.width * scale;
  std::optional<cv::Rect2d> best;
  double best_score = 0.0;
  for (const dlib::rect_detection& detection : found) {
    const dlib::rectangle& r = detection.rect;
    const double d = std::hypot(0.5 * (r.left() + r.right()) - centre.x, 0.5 * (r.top() + r.bottom()) - centre.y);
    if (d >= reach || (best && detection.detection_confidence <= best_score)) continue;
    best_score = detection.detection_confidence;
    best = cv::Rect2d(region.x + r.left() / scale, region.y + r.top() / scale, (r.width()) / scale, r.height() / scale);
  }
  return best;
}

std::vector<Eigen::Vector2d> LandmarkDetector::Predict(const cv::Mat& gray, const cv::Rect2d& box) const {
  CHECK(model_ != nullptr) << "LandmarkDetector::Predict before Load";
  CHECK_EQ(gray.type(), CV_8UC1);
  const dlib::cv_image<unsigned char> image(gray);
  const dlib::rectangle rect(static_cast<long>(std::lround(box.x)), static_cast<long>(std::lround(box.y)),
                             static_cast<long>(std::lround(box.x + box.width)) - 1,
                             static_cast<long>(std::lround(box.y + box.height)) - 1);
  const dlib::full_object_detection shape = model_->predictor(image, rect);
  std::vector<Eigen::Vector2d> points(shape.num_parts());
  for (unsigned long i = 0; i < shape.num_parts(); ++i) points[i] = Eigen::Vector2d(shape.part(i).x(), shape.part(i).y());
  return points;
}

}  // namespace facetrack
