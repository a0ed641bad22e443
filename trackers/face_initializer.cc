#include <facetrack/trackers/face_initializer.h>

#include <glog/logging.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <opencv2/imgproc.hpp>
#include <vector>

#include <facetrack/core/image_sampling.h>
#include <facetrack/core/option_check.h>

namespace facetrack {
namespace {

constexpr double kModelLipLineY = -0.461;  // Vertices 81-84, 87, 40: where the lips meet.
constexpr double kSmallestFacePx = 24.0;   // The LBP face cascade's window.
constexpr double kLipEdgeSearch = 0.05;    // Model units below the darkest row searched for the lower lip's brightest.
constexpr double kOutside = 1e300;         // A profile row outside the image.
// Parted lips (LocateMouth): a dark line under the teeth is looked for this
// far (model units) below the band under the upper lip, must rise again
// within kTeethDipSide on both sides by kTeethDipShare of the upper edge's
// contrast, and is looked for only where that contrast is kTeethEdgeShare
// of the profile's range.
constexpr double kTeethDipSearch = 0.04;
constexpr double kTeethDipSide = 0.025;
constexpr double kTeethDipShare = 0.3;
constexpr double kTeethEdgeShare = 0.5;

std::string CascadePath(const std::string& dir, const std::string& name) {
  if (std::filesystem::path(name).is_absolute()) return name;
  return (std::filesystem::path(dir) / name).lexically_normal().string();
}

bool LoadCascade(const std::string& path, cv::CascadeClassifier* cascade, std::string* error) {
  if (!std::filesystem::is_regular_file(path) || !cascade->load(path)) {
    *error = path + ": cannot load the Viola-Jones cascade (Debian package opencv-data)";
    return false;
  }
  return true;
}

// A re-detection's eye boxes, in face widths: the eye cascades' boxes on the
// synthetic set and the real videos are 0.17 to 0.38 face widths (1st to
// 99th percentile); the smallest sizes, the most costly to search, are left
// out. A first detection searches 0.1 to 0.5.
constexpr double kRedetectEyeMin = 0.15, kRedetectEyeMax = 0.42;
constexpr double kPairAgreement = 0.1;  // Face widths: a first detection's eye pairs that are averaged.

// The upper face box as the eye cascades see it: reduced to a face width of
// their choosing, equalised; the eye sizes searched follow the width.
class EyeImage {
 public:
  EyeImage(const cv::Mat& gray, const cv::Rect& face, const cv::Rect& upper, bool redetection)
      : gray_(gray), face_(face), upper_(upper), redetection_(redetection) {}

  // Reduced to face_px wide (0: full resolution); nothing to do when the
  // last call chose the same reduction.
  void ReduceTo(int face_px) {
    const double r = face_px > 0 ? std::min(1.0, static_cast<double>(face_px) / face_.width) : 1.0;
    if (r == reduce_) return;
    reduce_ = r;
    if (reduce_ < 1.0) {
      cv::resize(gray_(upper_), pixels_, cv::Size(), reduce_, reduce_, cv::INTER_AREA);
      cv::equalizeHist(pixels_, pixels_);
    } else {
      cv::equalizeHist(gray_(upper_), pixels_);
    }
    face_px_ = face_.width * reduce_;
    min_eye_ = std::max(8, static_cast<int>(face_px_ * (redetection_ ? kRedetectEyeMin : 0.1)));
    max_eye_ = static_cast<int>(face_px_ * (redetection_ ? kRedetectEyeMax : 0.5));
  }

  const cv::Mat& pixels() const { return pixels_; }
  int min_eye() const { return min_eye_; }
  int max_eye() const { return max_eye_; }
  double mid_x() const { return face_.x + face_.width / 2.0; }  // Full-frame pixels.
  // The column of pixels() at the face's middle moved by shift_faces face
  // widths (positive: toward the image right).
  int SplitColumn(double shift_faces) const {
    return std::clamp(static_cast<int>((mid_x() - upper_.x) * reduce_ + shift_faces * face_px_), 1, pixels_.cols - 1);
  }
  // A box found in `area` of pixels(): its centre and area in full-frame pixels.
  cv::Point2d CentreInFrame(const cv::Rect& area, const cv::Rect& box) const {
    return {upper_.x + (area.x + box.x + box.width / 2.0) / reduce_,
            upper_.y + (area.y + box.y + box.height / 2.0) / reduce_};
  }
  double AreaInFrame(const cv::Rect& box) const { return box.area() / (reduce_ * reduce_); }

 private:
  const cv::Mat& gray_;
  cv::Rect face_, upper_;
  bool redetection_;
  double reduce_ = -1.0, face_px_ = 0.0;
  int min_eye_ = 0, max_eye_ = 0;
  cv::Mat pixels_;
};

// The eye cascades' boxes so far: centres and areas in full-frame pixels.
struct EyeCandidates {
  std::vector<cv::Point2d> centres;
  std::vector<double> areas;
};

// One eye cascade's boxes on the eye image, added to the candidates.
void DetectEyes(cv::CascadeClassifier& cascade, const EyeImage& image, EyeCandidates* candidates) {
  // Where one half of the face already has an eye (a re-detection's further
  // cascade), the missing eye's half only, with the grouping relaxed from 3
  // neighbours to 2.
  const double mid = image.mid_x();
  const auto& c = candidates->centres;
  const bool right_seen = std::any_of(c.begin(), c.end(), [&](const cv::Point2d& p) { return p.x < mid; });
  const bool left_seen = std::any_of(c.begin(), c.end(), [&](const cv::Point2d& p) { return p.x > mid; });
  const cv::Mat& pixels = image.pixels();
  cv::Rect area(0, 0, pixels.cols, pixels.rows);
  if (right_seen != left_seen) {
    const int split = image.SplitColumn(right_seen ? -0.05 : 0.05);  // A twentieth of the face past the middle.
    area = right_seen ? cv::Rect(split, 0, pixels.cols - split, pixels.rows) : cv::Rect(0, 0, split, pixels.rows);
  }
  std::vector<cv::Rect> eyes;
  cascade.detectMultiScale(pixels(area), eyes, 1.1, right_seen != left_seen ? 2 : 3, cv::CASCADE_SCALE_IMAGE,
                           cv::Size(image.min_eye(), image.min_eye()), cv::Size(image.max_eye(), image.max_eye()));
  for (const cv::Rect& e : eyes) {
    candidates->centres.push_back(image.CentreInFrame(area, e));
    candidates->areas.push_back(image.AreaInFrame(e));
  }
}

// The best pair of the candidates: one eye in each half of the face, at
// similar heights, far enough apart; its score favours large, level eyes.
std::optional<EyePair> BestEyePair(const EyeCandidates& candidates, double mid_x, double face_width) {
  std::optional<EyePair> best;
  double best_score = -1.0;
  const std::vector<cv::Point2d>& centres = candidates.centres;
  for (size_t i = 0; i < centres.size(); ++i) {
    for (size_t j = 0; j < centres.size(); ++j) {
      const cv::Point2d& a = centres[i];
      const cv::Point2d& b = centres[j];
      if (!(a.x < mid_x && b.x > mid_x)) continue;
      const double dx = b.x - a.x, dy = std::abs(b.y - a.y);
      if (dx < 0.28 * face_width || dx > 0.65 * face_width || dy > 0.4 * dx) continue;
      const double score = std::min(candidates.areas[i], candidates.areas[j]) / (1.0 + dy);
      if (score > best_score) {
        best_score = score;
        best = EyePair{a, b};
      }
    }
  }
  return best;
}

// A first detection's pairs, one per eye cascade, averaged where they agree
// with the mean of those taken so far: each eye within `tolerance_px`.
class PairAverage {
 public:
  explicit PairAverage(double tolerance_px) : tolerance_px_(tolerance_px) {}
  void Add(const EyePair& pair) {
    if (count_ > 0 && !(Near(pair.right, sum_.right) && Near(pair.left, sum_.left))) return;
    sum_.right += pair.right;
    sum_.left += pair.left;
    ++count_;
  }
  std::optional<EyePair> Mean() const {
    if (count_ == 0) return std::nullopt;
    return EyePair{sum_.right / count_, sum_.left / count_};
  }

 private:
  bool Near(const cv::Point2d& p, const cv::Point2d& sum) const {
    return std::hypot(p.x - sum.x / count_, p.y - sum.y / count_) < tolerance_px_;
  }
  double tolerance_px_;
  EyePair sum_;
  int count_ = 0;
};

}  // namespace

bool FaceInitializerOptions::Check(std::string* error) const {
  return OptionCheck("", error)
             .AtLeast("min_face_px", min_face_px, 1)
             .AtLeast("detect_width_px", detect_width_px, 80)
             .That(!face_cascades.empty() && !eye_cascades.empty(), "at least one face and one eye cascade are needed")
             .Above("redetect_size_range", redetect_size_range, 1.0)
             .AtLeast("redetect_face_px", redetect_face_px, 40)
             .AtLeast("redetect_wide_face_px", redetect_wide_face_px, 40)
             .That(redetect_eye_face_px == 0 || redetect_eye_face_px >= 80,
                   "redetect_eye_face_px must be 0 (full resolution) or >= 80, got " +
                       std::to_string(redetect_eye_face_px))
             .That(redetect_full_eye_face_px == 0 || redetect_full_eye_face_px >= redetect_eye_face_px,
                   "redetect_full_eye_face_px must be 0 (full resolution) or >= redetect_eye_face_px (" +
                       std::to_string(redetect_eye_face_px) + "), got " + std::to_string(redetect_full_eye_face_px))
             .AtLeast("redetect_split_face_px", redetect_split_face_px, kSmallestFacePx)
             .AtLeast("redetect_full_search_every", redetect_full_search_every, 1)
             .AtLeast("redetect_full_eyes_every", redetect_full_eyes_every, 1)
             .Above("mouth_shape_factor", mouth_shape_factor, 0.0)
             .Above("max_landmark_rms", max_landmark_rms, 0.0)
             .InRange("confirm_score", confirm_score, -3.0, 3.0)
             .AtLeast("turned_gain_from", turned_gain_from, 0.0)
             .That(turned_gain_full == 0.0 || turned_gain_full > turned_gain_from,
                   "turned_gain_full must be 0 (the tilt held) or above turned_gain_from (" +
                       std::to_string(turned_gain_from) + "), got " + std::to_string(turned_gain_full))
             .ok() &&
         landmark_fit.Check(error);
}

LandmarkFitOptions FaceInitializerOptions::DefaultPlacementFit() {
  LandmarkFitOptions fit;
  // A detector's points: about 2 px of noise at 640x480, a few far off
  // where the face turns or is covered (docs/placement.md).
  fit.robust_loss_px = 4.0;
  fit.hold_tilt = true;
  // One frame's points tell the face's proportions from its pose poorly:
  // of the identity, only eq. 18's mouth unit, as the eyes' placement
  // (docs/placement.md measures the full identity).
  fit.shape_units = {"mouth_vertical_position"};
  // Nor the expression: the placement takes the face for neutral, and
  // units fitted to a detector's brow and lip points, then set to 0, had
  // pulled the pose by what they took up (docs/placement.md).
  fit.animation_units.clear();
  fit.solve.max_iterations = 20;
  return fit;
}

Eigen::Vector3d ModelRightEye(const CandideModel& model) {
  return 0.5 * (model.vertices.col(53) + model.vertices.col(56));
}
Eigen::Vector3d ModelLeftEye(const CandideModel& model) {
  return 0.5 * (model.vertices.col(23) + model.vertices.col(20));
}

// eq. 15-17 through a pinhole: the eyes lie behind the model origin
// (z = -0.056), so they look smaller and nearer the principal point than
// weak perspective says, by the share z / D (1.3 % at 47 cm, 4 px of
// position 320 px from the principal point). A few fixed-point steps
// scale and move the pose until the projected eyes are the detected ones.
void RefineEyePlacement(const CandideModel& model, const Camera& camera, const Eigen::Vector2d& r,
                        const Eigen::Vector2d& l, Pose* pose) {
  for (int step = 0; step < 3; ++step) {
    const PoseCamera<double> view(pose->data(), camera);
    const Eigen::Vector2d pr = view.Project(ModelRightEye(model)), pl = view.Project(ModelLeftEye(model));
    pose->params[Pose::kScale] *= (r - l).norm() / (pr - pl).norm();
    const PoseCamera<double> scaled(pose->data(), camera);
    const Eigen::Vector2d mid = 0.5 * (scaled.Project(ModelRightEye(model)) + scaled.Project(ModelLeftEye(model)));
    pose->params[Pose::kTx] += 0.5 * (r + l).x() - mid.x();
    pose->params[Pose::kTy] += 0.5 * (r + l).y() - mid.y();
  }
}

Pose PoseFromEyes(const CandideModel& model, const Camera& camera, const cv::Point2d& right_eye,
                  const cv::Point2d& left_eye) {
  const Eigen::Vector2d r(right_eye.x, right_eye.y), l(left_eye.x, left_eye.y);
  // eq. 14 with image v pointing down: e = (right - left) / |right - left|,
  // rz = -(acos(e_y) - pi/2), positive counter-clockwise in the image.
  const Eigen::Vector2d e = (r - l).normalized();
  const double rz = -(std::acos(std::clamp(e.y(), -1.0, 1.0)) - kPi / 2.0);
  // eq. 15: pixels of eye distance per model unit of eye distance.
  const double s = (r - l).norm() / (ModelLeftEye(model) - ModelRightEye(model)).head<2>().norm();
  // eq. 16, 17: the translation that puts the model's eye midpoint on the
  // detected one (the mean of the two eyes' corrections).
  Pose pose(0.0, 0.0, rz, s, 0.0, 0.0);
  const Eigen::Vector2d projected =
      0.5 * (ProjectWeakPerspective(pose, ModelRightEye(model)) + ProjectWeakPerspective(pose, ModelLeftEye(model)));
  const Eigen::Vector2d correction = projected - 0.5 * (r + l);
  pose.params[Pose::kTx] = -correction.x();
  pose.params[Pose::kTy] = -correction.y();
  if (camera.pinhole()) RefineEyePlacement(model, camera, r, l, &pose);
  return pose;
}

bool FaceInitializer::Load(const FaceInitializerOptions& options, std::string* error) {
  if (!options.Check(error)) return false;
  options_ = options;
  faces_.clear();
  eyes_.clear();
  for (auto [classifiers, names] :
       {std::pair{&faces_, &options.face_cascades}, std::pair{&eyes_, &options.eye_cascades}}) {
    for (const std::string& name : *names) {
      classifiers->emplace_back();
      if (!LoadCascade(CascadePath(options.cascade_dir, name), &classifiers->back(), error)) return false;
    }
  }
  if (!LoadCascade(CascadePath(options.cascade_dir, options.redetect_face_cascade), &redetect_face_, error)) {
    return false;
  }
  landmarks_ = LandmarkDetector();
  return !options.use_landmarks || landmarks_.Load(options.landmark_model, error);
}

std::optional<FaceInitialization> FaceInitializer::Place(const cv::Mat& gray, const CandideModel& model,
                                                         const Camera& camera, const cv::Rect& roi,
                                                         double expected_face_px, int failed_tries, cv::Rect* seen_face,
                                                         bool seen_before, const Pose* tilt) {
  if (!uses_landmarks()) {
    return Detect(gray, model, camera, roi, expected_face_px, failed_tries, seen_face, seen_before);
  }
  const std::optional<cv::Rect> face = FindFace(gray, roi, expected_face_px, failed_tries);
  if (!face) return std::nullopt;
  if (auto placed = PlaceOnLandmarks(gray, model, camera, *face, tilt)) return placed;
  // A face the landmarks cannot place (dlib's detector does not confirm
  // it, or the fit fails: a head turned far, at a re-acquisition): the
  // eyes' placement, which refuses what has no pair of eyes.
  return Detect(gray, model, camera, roi, expected_face_px, failed_tries, seen_face, seen_before);
}

std::optional<cv::Rect> FaceInitializer::FindFace(const cv::Mat& gray, const cv::Rect& roi, double expected_face_px,
                                                  int failed_tries) {
  CHECK_EQ(gray.type(), CV_8UC1);
  const cv::Rect frame(0, 0, gray.cols, gray.rows);
  cv::Rect face;
  bool face_found = false;
  // The searches of Detect(), faces only (Search::seen_face).
  const auto search = [&](Search s) {
    s.seen_face = &face;
    DetectIn(gray, CandideModel(), Camera(), s, &face_found);
    return !face.empty();
  };
  const bool redetection = !roi.empty() && expected_face_px > 0.0;
  if (!redetection) {
    // The LBP cascade first, in a third of the Haar cascades' time: the
    // landmark placement confirms its box with dlib's detector, so its
    // looser boxes do no harm. The Haar cascades where it finds none.
    if (search({frame, 0.0, 0, true, 0}) || search({frame, 0.0, 0, false, 0})) return face;
    return std::nullopt;
  }
  if ((failed_tries + 1) % options_.redetect_full_search_every == 0) {
    if (search({frame, 0.0, 0, true, 0})) return face;
    return std::nullopt;
  }
  const cv::Rect region = roi & frame;
  if (region.width >= options_.min_face_px && region.height >= options_.min_face_px &&
      search({region, expected_face_px, options_.redetect_face_px, true, 0})) {
    return face;
  }
  if (search({frame, expected_face_px, options_.redetect_wide_face_px, true, 0})) return face;
  return std::nullopt;
}

std::optional<FaceInitialization> FaceInitializer::PlaceOnLandmarks(const cv::Mat& gray, const CandideModel& model,
                                                                    const Camera& camera, const cv::Rect& face,
                                                                    const Pose* tilt) const {
  // The cascade's box confirmed by the detector the predictor was trained
  // with, in whose box it then runs: the cascades' false faces (in noise,
  // in the background) are refused here (docs/placement.md).
  const std::optional<cv::Rect2d> box = landmarks_.Confirm(gray, face, options_.confirm_score);
  if (!box) return std::nullopt;
  return PlaceOnPoints(gray, model, camera, landmarks_.Predict(gray, *box), face, nullptr, tilt);
}

bool FaceInitializer::FitTurn(const CandideModel& model, const std::vector<Eigen::Vector2d>& points,
                              LandmarkFitOptions options, LandmarkFit* fit) const {
  // The evidence: how much closer the points come with the yaw free. A
  // face's left and right mirror each other, so its own proportions hide
  // a turn least there; the pitch trades with the heights of its features.
  const Pose frontal = fit->pose;
  options.hold_tilt = false;
  options.hold_rx = true;
  LandmarkFit yawed;
  std::string error;
  if (!FitModelToLandmarks(model, points, options, &yawed, &error, &frontal)) return false;
  const double gain = (fit->rms_px - yawed.rms_px) / std::max(LandmarkEyeDistance(points), 1.0);
  const double share = std::clamp(
      (gain - options_.turned_gain_from) / (options_.turned_gain_full - options_.turned_gain_from), 0.0, 1.0);
  VLOG(1) << "placement: the yaw fitted at " << yawed.pose.ry() * kDegreesPerRadian << " deg brings the points " << gain
          << " eye distances closer; the turn taken at " << share;
  if (share == 0.0) return false;
  // The turn: rx and ry fitted together, then held at their share.
  options.hold_rx = false;
  LandmarkFit turned;
  if (!FitModelToLandmarks(model, points, options, &turned, &error, &frontal)) return false;
  if (share == 1.0) {
    *fit = turned;
    return true;
  }
  Pose partly = turned.pose;
  partly.params[Pose::kRx] *= share;
  partly.params[Pose::kRy] *= share;
  options.hold_tilt = true;
  LandmarkFit between;
  if (!FitModelToLandmarks(model, points, options, &between, &error, &partly)) return false;
  *fit = between;
  return true;
}

void FaceInitializer::FitAtTilt(const CandideModel& model, const std::vector<Eigen::Vector2d>& points,
                                LandmarkFitOptions options, const Pose& tilt, LandmarkFit* fit) {
  Pose from = fit->pose;
  from.params[Pose::kRx] = tilt.rx();
  from.params[Pose::kRy] = tilt.ry();
  options.hold_tilt = true;
  LandmarkFit held;
  std::string error;
  if (FitModelToLandmarks(model, points, options, &held, &error, &from)) *fit = held;
}

std::optional<FaceInitialization> FaceInitializer::PlaceOnPoints(const cv::Mat& gray, const CandideModel& model,
                                                                 const Camera& camera,
                                                                 const std::vector<Eigen::Vector2d>& points,
                                                                 const cv::Rect& face, const Pose* start,
                                                                 const Pose* tilt) const {
  LandmarkFitOptions options = options_.landmark_fit;
  options.camera = camera;
  LandmarkFit fit;
  std::string error;
  if (!FitModelToLandmarks(model, points, options, &fit, &error, start)) return std::nullopt;
  // Refused on the fit with its tilt held, before a turn may follow the
  // points better: a predictor lost in a wrong box is followed by a turned
  // model as well (docs/placement.md, "A turned face").
  const double eye_distance = std::max(LandmarkEyeDistance(points), 1.0);
  if (fit.rms_px / eye_distance > options_.max_landmark_rms) return std::nullopt;
  if (start == nullptr && options_.turned_gain_full > 0.0 && FitTurn(model, points, options, &fit) && tilt != nullptr) {
    FitAtTilt(model, points, options, *tilt, &fit);
  }
  FaceInitialization init;
  init.right_eye = cv::Point2d(0.5 * (points[36] + points[39]).x(), 0.5 * (points[36] + points[39]).y());
  init.left_eye = cv::Point2d(0.5 * (points[42] + points[45]).x(), 0.5 * (points[42] + points[45]).y());
  init.landmark_rms = fit.rms_px / eye_distance;
  init.pose = fit.pose;
  init.shape = fit.shape;
  // The mouth unit from eq. 18's lip line at the fitted pose, not the fit's:
  // the mouth tracker's templates are cut at that line (with the fit's
  // unit, lenna's mouth units correlated 0.70 with the truth, against 0.96;
  // docs/placement.md).
  LocateMouth(gray, camera, &init);
  const int mouth_unit = model.FindShapeUnit("mouth_vertical_position");
  if (mouth_unit >= 0) init.shape[mouth_unit] = init.mouth_shape;
  init.face = face;
  init.landmarks = points;
  return init;
}

double LandmarkEyeDistance(const std::vector<Eigen::Vector2d>& points) {
  return (0.5 * (points[42] + points[45]) - 0.5 * (points[36] + points[39])).norm();
}

double LandmarkDisagreement(const std::vector<Eigen::Vector2d>& points, const std::vector<Eigen::Vector2d>& reference) {
  const double eye_distance = LandmarkEyeDistance(reference);
  double sum = 0.0;
  for (int i = 17; i < 68; ++i) sum += (points[i] - reference[i]).norm();
  return sum / 51.0 / std::max(eye_distance, 1.0);
}

std::optional<FaceInitialization> FaceInitializer::Detect(const cv::Mat& gray, const CandideModel& model,
                                                          const Camera& camera, const cv::Rect& roi,
                                                          double expected_face_px, int failed_tries,
                                                          cv::Rect* seen_face, bool seen_before) {
  CHECK_EQ(gray.type(), CV_8UC1);
  const cv::Rect frame(0, 0, gray.cols, gray.rows);
  bool face_found = false;
  if (seen_face != nullptr) *seen_face = cv::Rect();
  if (!roi.empty() && expected_face_px > 0.0) {
    // The whole frame at every size covers roi too, in two halves on two
    // tries in a row: the faces below redetect_split_face_px, then those
    // above on an image reduced further (every = 1: the halves in turn on
    // every try). Its eyes on the reduced face, or, with seen_face, on the
    // next try. No frame pays for more than one of these.
    const int every = options_.redetect_full_search_every;
    const int t = failed_tries;
    const bool small_half = every == 1 ? t % 2 == 0 : (t + 1) % every == 0;
    const bool large_half = every == 1 ? t % 2 == 1 : t % every == 0 && t > 0;
    if (!seen_before && (small_half || large_half)) {
      Search every_size{frame, 0.0, 0, true, options_.redetect_eye_face_px};
      const double split = options_.redetect_split_face_px;
      if (small_half) {
        every_size.max_face_px = split;
      } else {
        every_size.min_face_px = split;
        every_size.reduce = std::min(
            1.0, std::min(static_cast<double>(options_.detect_width_px) / frame.width, kSmallestFacePx / split));
      }
      every_size.seen_face = seen_face;
      if (small_half && options_.min_face_px >= split) return std::nullopt;  // Nothing that small is searched for.
      return DetectIn(gray, model, camera, every_size, &face_found);
    }
    // The eyes on the face reduced to redetect_eye_face_px, but reduced only
    // to redetect_full_eye_face_px on every redetect_full_eyes_every-th try.
    const int eye_face_px = (failed_tries + 1) % options_.redetect_full_eyes_every == 0
                                ? options_.redetect_full_eye_face_px
                                : options_.redetect_eye_face_px;
    const cv::Rect region = roi & frame;
    if (region.width >= options_.min_face_px && region.height >= options_.min_face_px) {
      if (auto found =
              DetectIn(gray, model, camera, {region, expected_face_px, options_.redetect_face_px, true, eye_face_px},
                       &face_found)) {
        return found;
      }
    }
    // A face where it was, its eyes not showing in this frame: the next
    // frame's try costs less than the rest of this frame.
    if (face_found) return std::nullopt;
    return DetectIn(gray, model, camera, {frame, expected_face_px, options_.redetect_wide_face_px, true, eye_face_px},
                    &face_found);
  }
  return DetectIn(gray, model, camera, {frame, 0.0, 0, false, 0}, &face_found);
}

struct FaceInitializer::FaceSearchImage {
  cv::Rect region;  // Of the frame, full-frame pixels.
  double reduce = 1.0;
  cv::Mat pixels;                // The region reduced and equalised.
  int min_face = 0, max_face = 0;  // Sizes searched, pixels of `pixels` (max 0: no limit).
};

std::optional<FaceInitialization> FaceInitializer::DetectIn(const cv::Mat& gray, const CandideModel& model,
                                                            const Camera& camera, const Search& search,
                                                            bool* face_found) {
  *face_found = false;
  const FaceSearchImage image = ReduceForFaces(gray, search);
  // Each face cascade in turn (a re-detection's one), until a face of it
  // shows two eyes.
  const size_t num_cascades = search.redetection ? 1 : faces_.size();
  for (size_t c = 0; c < num_cascades; ++c) {
    const std::vector<cv::Rect> faces = FacesIn(image, search.redetection ? redetect_face_ : faces_[c]);
    *face_found = *face_found || !faces.empty();
    for (const cv::Rect& face : faces) {
      if (search.seen_face != nullptr) {
        *search.seen_face = face;  // The largest; its eyes are left to the next try.
        return std::nullopt;
      }
      if (const std::optional<EyePair> eyes = FindEyes(gray, face, search)) {
        return PlaceOnEyes(gray, model, camera, face, *eyes);
      }
    }
  }
  return std::nullopt;
}

FaceInitializer::FaceSearchImage FaceInitializer::ReduceForFaces(const cv::Mat& gray, const Search& search) const {
  // The cascade's cost grows with the pixel count and with the number of
  // sizes searched. A face of known size is searched at that size only, on
  // an image where it is search.reduced_face_px wide.
  const double expected_face_px = search.expected_face_px;
  const bool known_size = expected_face_px > 0.0;
  FaceSearchImage image;
  image.region = search.region;
  image.reduce = known_size ? std::min(1.0, search.reduced_face_px / expected_face_px)
                 : search.reduce > 0.0
                     ? search.reduce
                     : std::min(1.0, static_cast<double>(options_.detect_width_px) / search.region.width);
  cv::resize(gray(search.region), image.pixels, cv::Size(), image.reduce, image.reduce, cv::INTER_AREA);
  cv::equalizeHist(image.pixels, image.pixels);
  const double smallest = search.min_face_px > 0.0 ? search.min_face_px : options_.min_face_px;
  image.min_face = known_size
                       ? std::max(20, static_cast<int>(expected_face_px * image.reduce / options_.redetect_size_range))
                       : std::max(20, static_cast<int>(smallest * image.reduce));
  image.max_face = known_size ? static_cast<int>(expected_face_px * image.reduce * options_.redetect_size_range)
                   : search.max_face_px > 0.0 ? static_cast<int>(std::ceil(search.max_face_px * image.reduce))
                                              : 0;
  return image;
}

std::vector<cv::Rect> FaceInitializer::FacesIn(const FaceSearchImage& image, cv::CascadeClassifier& cascade) {
  std::vector<cv::Rect> found;
  cascade.detectMultiScale(image.pixels, found, 1.1, 3, cv::CASCADE_SCALE_IMAGE,
                           cv::Size(image.min_face, image.min_face), cv::Size(image.max_face, image.max_face));
  std::sort(found.begin(), found.end(), [](const cv::Rect& a, const cv::Rect& b) { return a.area() > b.area(); });
  std::vector<cv::Rect> faces;  // Full-frame pixels, the largest first.
  for (const cv::Rect& f : found) {
    faces.emplace_back(image.region.x + cvRound(f.x / image.reduce), image.region.y + cvRound(f.y / image.reduce),
                       cvRound(f.width / image.reduce), cvRound(f.height / image.reduce));
  }
  return faces;
}

std::optional<EyePair> FaceInitializer::FindEyes(const cv::Mat& gray, const cv::Rect& face, const Search& search) {
  // Eyes in the upper part of the face box.
  const cv::Rect upper =
      cv::Rect(face.x, face.y + face.height / 6, face.width, face.height / 2) & cv::Rect(0, 0, gray.cols, gray.rows);
  if (upper.empty()) return std::nullopt;
  // The eye cascades in turn. A first detection, the reference of the whole
  // track, runs each on the whole region and averages the pairs that agree
  // (each eye within kPairAgreement face widths of the first pair's): over
  // the set's first frames the scale's spread fell where two pairs were
  // found (docs/decisions.md). A re-detection, bounded in time, stops at the
  // first pair; a further cascade runs only on the half of the face where no
  // eye was found yet, and pairs eyes of different cascades
  // (docs/decisions.md, "Re-detection ...").
  EyeImage image(gray, face, upper, search.redetection);
  EyeCandidates candidates;
  PairAverage average(kPairAgreement * face.width);
  for (size_t k = 0; k < eyes_.size(); ++k) {
    // search.eye_face_px for the first cascade. A re-detection's further
    // cascades (the glasses' one, the slow one) stay at the quick tries'
    // redetect_eye_face_px even in a thorough try: larger, they cost more
    // and found no more heads (docs/performance.md).
    image.ReduceTo(search.redetection && k > 0 ? options_.redetect_eye_face_px : search.eye_face_px);
    if (!search.redetection) candidates = EyeCandidates();
    DetectEyes(eyes_[k], image, &candidates);
    const std::optional<EyePair> pair = BestEyePair(candidates, image.mid_x(), face.width);
    if (search.redetection && pair) return pair;
    if (pair) average.Add(*pair);
  }
  return average.Mean();
}

FaceInitialization FaceInitializer::PlaceOnEyes(const cv::Mat& gray, const CandideModel& model, const Camera& camera,
                                                const cv::Rect& face, const EyePair& eyes) const {
  FaceInitialization init;
  init.face = face;
  // The cascade's bias taken away (options: eye_box_offset).
  const double distance = std::hypot(eyes.left.x - eyes.right.x, eyes.left.y - eyes.right.y);
  const cv::Point2d bias(options_.eye_box_offset_x * distance, options_.eye_box_offset_y * distance);
  init.right_eye = eyes.right - bias;
  init.left_eye = eyes.left - bias;
  init.pose = PoseFromEyes(model, camera, init.right_eye, init.left_eye);
  LocateMouth(gray, camera, &init);
  return init;
}

void FaceInitializer::LocateMouth(const cv::Mat& gray, const Camera& camera, FaceInitialization* init) const {
  init->mouth_model_y = kModelLipLineY;
  init->mouth_shape = 0.0;
  if (!options_.locate_mouth) return;
  // No mouth cascade ships with OpenCV 4: the lip line is found in the grey
  // profile of the face's lower middle, sampled in model coordinates through
  // the pose (docs/decisions.md).
  const PoseCamera<double> view(init->pose.data(), camera);
  double darkest = kOutside;
  std::vector<double> profile;
  const double y_from = -0.33, y_to = -0.62, step = 0.005;
  for (double y = y_from; y >= y_to; y -= step) {
    double sum = 0.0;
    int n = 0;
    for (double x = -0.12; x <= 0.12; x += 0.02) {
      const Eigen::Vector2d uv = view.Project(Eigen::Vector3d(x, y, 0.1));
      if (!InsideImage(uv.x(), uv.y(), gray.cols, gray.rows)) continue;
      sum += SampleBilinear(gray, uv.x(), uv.y());
      ++n;
    }
    profile.push_back(n > 0 ? sum / n : kOutside);
  }
  // Smoothed over three rows. The darkest row is the upper lip, the darker
  // of the two lips in grey; the lips meet at its lower edge: where the
  // profile, going down, is half-way from that minimum to the brightest row
  // within kLipEdgeSearch below it (the lower lip). Taking the darkest row
  // itself put the lip line 0.02 to 0.04 model units high on both faces of
  // the synthetic set (docs/decisions.md).
  std::vector<double> smooth(profile.size(), kOutside);
  size_t k_min = 0;
  for (size_t k = 1; k + 1 < profile.size(); ++k) {
    smooth[k] = (profile[k - 1] + profile[k] + profile[k + 1]) / 3.0;
    if (smooth[k] < darkest) {
      darkest = smooth[k];
      k_min = k;
    }
  }
  if (k_min == 0) return;  // No row inside the image.
  // The fractional row between k_from and k_to where the profile crosses level.
  const auto crossing = [&smooth](size_t k_from, size_t k_to, double level) {
    const bool rising = smooth[k_to] > smooth[k_from];
    for (size_t k = k_from + 1; k <= k_to; ++k) {
      if (rising ? smooth[k] >= level : smooth[k] <= level) {
        return (k - 1) + (level - smooth[k - 1]) / (smooth[k] - smooth[k - 1]);
      }
    }
    return static_cast<double>(k_to);
  };
  const auto rows = [step](double model_units) { return static_cast<size_t>(model_units / step + 0.5); };
  const size_t k_end = std::min(profile.size() - 1, k_min + rows(kLipEdgeSearch));
  size_t k_max = k_min;
  for (size_t k = k_min + 1; k < k_end; ++k) {
    if (smooth[k] < kOutside && smooth[k] > smooth[k_max]) k_max = k;
  }
  double edge_k = static_cast<double>(k_min);
  if (k_max > k_min) {
    edge_k = crossing(k_min, k_max, 0.5 * (darkest + smooth[k_max]));
    // Parted lips: the bright band below the upper lip is the teeth when a
    // dark line (the lower lip's inner edge) follows it closely and the
    // profile rises again on both sides of that line by kTeethDipShare of the
    // upper edge's contrast. The closed model's lips then meet at the lower
    // lip's upper edge, half-way down from the band to that line, where a fit
    // to the face's landmarks puts them (docs/decisions.md, "Parted lips").
    // Only where the upper edge is clear: a blurred frame's few grey levels
    // of contrast make any ripple such a line.
    const size_t side = rows(kTeethDipSide);
    const size_t k_dip_end = std::min(profile.size() - 1 - side, k_max + rows(kTeethDipSearch));
    size_t k_dip = k_max;
    for (size_t k = k_max + 1; k <= k_dip_end; ++k) {
      if (smooth[k] < smooth[k_dip]) k_dip = k;
    }
    double left = smooth[k_dip], right = smooth[k_dip];
    for (size_t k = std::max<size_t>(1, k_dip - std::min(side, k_dip)); k < k_dip; ++k) {
      if (smooth[k] < kOutside) left = std::max(left, smooth[k]);
    }
    for (size_t k = k_dip + 1; k <= k_dip + side; ++k) {
      if (smooth[k] < kOutside) right = std::max(right, smooth[k]);
    }
    double brightest = darkest;
    for (double v : smooth) {
      if (v < kOutside) brightest = std::max(brightest, v);
    }
    const double contrast = smooth[k_max] - darkest;
    if (k_dip > k_max && contrast >= kTeethEdgeShare * (brightest - darkest) &&
        std::min(left, right) - smooth[k_dip] >= kTeethDipShare * contrast) {
      edge_k = crossing(k_max, k_dip, 0.5 * (smooth[k_max] + smooth[k_dip]));
    }
  }
  init->mouth_model_y = y_from - edge_k * step;
  // eq. 18: the shape unit that moves the model's lip line there.
  init->mouth_shape = std::clamp(options_.mouth_shape_factor * (init->mouth_model_y - kModelLipLineY), -1.5, 1.5);
}

FaceInitialization FaceInitializer::PlaceAt(const cv::Mat& gray, const Camera& camera, const Pose& pose) const {
  FaceInitialization init;
  init.pose = pose;
  LocateMouth(gray, camera, &init);
  return init;
}

}  // namespace facetrack
