#pragma once

#include <optional>
#include <string>
#include <vector>

#include <opencv2/core.hpp>
#include <opencv2/objdetect.hpp>

#include <facetrack/core/candide_model.h>
#include <facetrack/core/camera.h>
#include <facetrack/core/pose.h>
#include <facetrack/trackers/landmark_detector.h>
#include <facetrack/trackers/landmark_fit.h>

namespace facetrack {

struct FaceInitializerOptions {
  std::string cascade_dir = "/usr/share/opencv4/haarcascades";  // Debian's opencv-data.
  // Cascades in cascade_dir (relative paths are taken from there), tried in
  // order until one finds a face and then until one finds a pair of eyes in
  // it (the second eye cascade is trained on faces with glasses).
  std::vector<std::string> face_cascades = {"haarcascade_frontalface_alt2.xml", "haarcascade_frontalface_default.xml"};
  std::vector<std::string> eye_cascades = {"haarcascade_eye.xml", "haarcascade_eye_tree_eyeglasses.xml"};
  int min_face_px = 48;       // Smallest face searched for, pixels of the full frame. > 0.
  int detect_width_px = 320;  // The frame is reduced to this width for the face search. >= 80.
  bool locate_mouth = true;   // Fit the mouth's vertical shape unit (eq. 18) at initialisation.
  // Where the eye cascade's box centre sits from the eye's centre (the mean
  // of its corners), in eye distances, image x right and y down: the boxes
  // sit high and a little to the image left. The default is the mean of the
  // offsets measured on a photo's landmarks and on the synthetic set's first
  // frames (docs/decisions.md).
  double eye_box_offset_x = -0.027;
  double eye_box_offset_y = -0.045;
  double mouth_shape_factor = 10.0;  // eq. 18: f, shape-unit steps per model unit of mouth offset. > 0.
  // The face cascade of every re-detection (a relative path is taken from
  // cascade_dir): the LBP frontal face finds the faces of the synthetic set
  // and the real videos as often as the first Haar cascade does, its boxes a
  // little wider on the same centre, in a fraction of its time (docs/decisions.md).
  std::string redetect_face_cascade = "../lbpcascades/lbpcascade_frontalface.xml";
  // Re-detection near a face of known size (Detect's expected_face_px),
  // after failed_tries failed ones, which the Pipeline counts:
  // - faces from 1/range to range times that size, with
  //   redetect_face_cascade, on the region reduced so that the expected face
  //   is redetect_face_px wide;
  // - the eyes (0.15 to 0.42 face widths, not 0.1 to 0.5 as at a first
  //   detection) on the face reduced to redetect_eye_face_px, but to
  //   redetect_full_eye_face_px (0: full resolution) on every
  //   redetect_full_eyes_every-th try;
  // - a face found there without a pair of eyes ends the frame's search (its
  //   eyes do not show in this frame); where none was found, the whole frame
  //   at the known size, reduced so that the face is redetect_wide_face_px;
  // - on every redetect_full_search_every-th try and the one after it,
  //   instead of all that, the whole frame at every size, in two halves: the
  //   faces below redetect_split_face_px on the first, those above on the
  //   second (on an image where that size is the cascade's 24 px window);
  //   the eyes on the reduced face (1: the halves in turn on every try).
  // A first detection searches every size with every cascade in
  // face_cascades, the eyes at full resolution with every eye cascade, their
  // agreeing pairs averaged (docs/decisions.md, "Re-detection" and "A first
  // detection averages its eye cascades' pairs").
  double redetect_size_range = 1.6;     // > 1.
  int redetect_face_px = 80;            // >= 40.
  int redetect_wide_face_px = 40;       // >= 40.
  int redetect_eye_face_px = 120;       // 0 or >= 80.
  int redetect_full_search_every = 15;  // >= 1.
  int redetect_full_eyes_every = 2;     // >= 1.
  // The face's width for those tries' first eye cascade (the further ones
  // stay at redetect_eye_face_px): at full resolution a large face's two eye
  // cascades are most of a re-detection's time (docs/performance.md).
  int redetect_full_eye_face_px = 160;  // 0 or >= redetect_eye_face_px.
  // Where the every-size search splits in two, full-frame pixels: each half
  // takes less than half of the whole search's time (docs/performance.md). >= 24.
  double redetect_split_face_px = 80.0;
  // The placement (docs/placement.md): from 68 landmarks, dlib's predictor
  // in the face box and a fit of the pose, the shape units and the
  // expression to them (LandmarkFitOptions, through the pipeline's camera);
  // false: eq. 14-18 from the eyes, the thesis's. By default the landmarks
  // where the build has dlib.
  bool use_landmarks = LandmarkDetector::Available();
  std::string landmark_model = kDefaultLandmarkModel;
  // The lowest score of dlib's face detector that confirms a cascade's face
  // box (LandmarkDetector::Confirm; dlib's own threshold is 0). A grey,
  // soft photograph's face scored -0.03 to -0.75 where the set's faces
  // score above 0.4 and the cascade's boxes in noise below -0.9
  // (docs/placement.md, "A face the detector barely confirms").
  double confirm_score = -0.8;  // -3..3.
  LandmarkFitOptions landmark_fit = DefaultPlacementFit();
  // A placement whose fit leaves the landmarks further than this share of
  // their eye distance (RMS) is refused: the predictor lost in a wrong box,
  // or a face the model with its tilt held cannot follow. > 0.
  double max_landmark_rms = 0.25;
  // A turned face: a placement without a start (the first, or after a
  // loss) also fits the yaw. The gain, how much closer that brings the
  // points (RMS, a share of their eye distance), decides how much of the
  // turn (rx and ry, fitted together) is kept: none up to turned_gain_from
  // (the face is taken for frontal, as eq. 14-17 do), all from
  // turned_gain_full, a share in between. One frame's points tell a turn
  // from the face's own proportions only to within about 10 degrees of yaw
  // and worse in pitch (docs/placement.md, "A turned face").
  // turned_gain_full 0: the tilt always held.
  double turned_gain_from = 0.03;  // >= 0.
  double turned_gain_full = 0.05;  // 0 or > turned_gain_from.
  bool Check(std::string* error) const;
  // The placement's fit: robust, and fewer iterations than a photo's.
  static LandmarkFitOptions DefaultPlacementFit();
};

// What initialisation found (thesis section 4.2.1).
struct FaceInitialization {
  Pose pose;                        // rx = ry = 0; rz, s, (tx, ty) from the eyes (eq. 14-17).
  double mouth_shape = 0.0;         // eq. 18: the "mouth vertical position" shape unit.
  cv::Rect face;                    // The Viola-Jones face box, full-frame pixels.
  cv::Point2d right_eye, left_eye;  // Subject's right (image left) and left eye centres.
  double mouth_model_y = 0.0;       // Where the lip line was found, model units.
  // A landmark placement's: every shape unit (sigma of eq. 5, mouth_shape
  // among them), the 68 points and the fit's RMS in eye distances. Empty
  // and 0 for the eyes' placement.
  Eigen::VectorXd shape;
  std::vector<Eigen::Vector2d> landmarks;
  double landmark_rms = 0.0;
};

// Two eye centres, full-frame pixels: the subject's right (the image left)
// and left.
struct EyePair {
  cv::Point2d right, left;
};

// Viola-Jones face and eye detection, then the model's placement. Holds only
// the loaded cascades: no per-frame state.
class FaceInitializer {
 public:
  // Loads the cascades (and the landmark model when options.use_landmarks);
  // false with a message naming the file that failed.
  bool Load(const FaceInitializerOptions& options, std::string* error);
  bool uses_landmarks() const { return landmarks_.loaded(); }

  // The placement the options choose: Detect() from the eyes, or a face box
  // (FindFace) and PlaceOnLandmarks(), with Detect() where that fails; the
  // same arguments as Detect(), and PlaceOnPoints()'s tilt.
  std::optional<FaceInitialization> Place(const cv::Mat& gray, const CandideModel& model, const Camera& camera,
                                          const cv::Rect& roi = cv::Rect(), double expected_face_px = 0.0,
                                          int failed_tries = 0, cv::Rect* seen_face = nullptr, bool seen_before = false,
                                          const Pose* tilt = nullptr);

  // The largest face in an 8-bit grey frame, its Viola-Jones box: the whole
  // frame at every size without roi (the LBP cascade, then the Haar ones); with roi and expected_face_px, a
  // re-detection: roi at about that size, then the whole frame at about that
  // size, the whole frame at every size on every redetect_full_search_every-th try.
  std::optional<cv::Rect> FindFace(const cv::Mat& gray, const cv::Rect& roi = cv::Rect(), double expected_face_px = 0.0,
                                   int failed_tries = 0);

  // The model placed on the 68 landmarks of the face in a Viola-Jones box:
  // the box confirmed by dlib's face detector (LandmarkDetector::Confirm),
  // the predictor in its box, then PlaceOnPoints(). Needs uses_landmarks().
  std::optional<FaceInitialization> PlaceOnLandmarks(const cv::Mat& gray, const CandideModel& model,
                                                     const Camera& camera, const cv::Rect& face,
                                                     const Pose* tilt = nullptr) const;
  // The model fitted to 68 points of the 8-bit grey frame (from `start` when
  // given, else from their eyes), eq. 18's mouth unit located there at the
  // fitted pose. Nothing when the fit does not converge or leaves the points
  // too far (max_landmark_rms). face: the box to remember (may be empty).
  // The tilt (rx, ry) is the frontal one, or a turn the points show
  // (FitTurn). With `tilt`, such a turn gives way to that pose's rx and ry,
  // held (FitAtTilt): a re-acquisition soon after a head was lost under an
  // occluder, whose points on a face still partly covered read a turn
  // poorly (PipelineOptions::reacquire_tilt_frames).
  std::optional<FaceInitialization> PlaceOnPoints(const cv::Mat& gray, const CandideModel& model, const Camera& camera,
                                                  const std::vector<Eigen::Vector2d>& points, const cv::Rect& face,
                                                  const Pose* start = nullptr, const Pose* tilt = nullptr) const;
  // The predictor alone, in the box of 68 points (the tracked mesh's).
  std::vector<Eigen::Vector2d> PredictNear(const cv::Mat& gray, const std::vector<Eigen::Vector2d>& points) const {
    return landmarks_.Predict(gray, LandmarkBoxFromPoints(points));
  }

  // Looks for a face with two eyes in an 8-bit grey frame; nothing when there
  // is none (or the eyes are not found: the caller tries again on the next
  // frame rather than guess). Without a region, the whole frame at every
  // size. With roi (where the face was last seen) and expected_face_px (its
  // size there), a re-detection after failed_tries failed ones: roi at about
  // that size, then, unless a face showed in roi without its eyes, the whole
  // frame at about that size; the whole frame at every size alone on the
  // redetect_full_search_every-th try (the options). With seen_face, that
  // every-size try only looks for faces: it returns nothing and sets
  // *seen_face to the largest face's box (empty when none), and the next
  // try, given that box as roi, its width as expected_face_px and
  // seen_before, searches it for its eyes at that size (the Pipeline does
  // this: no frame pays for both searches).
  std::optional<FaceInitialization> Detect(const cv::Mat& gray, const CandideModel& model, const Camera& camera,
                                           const cv::Rect& roi = cv::Rect(), double expected_face_px = 0.0,
                                           int failed_tries = 0, cv::Rect* seen_face = nullptr,
                                           bool seen_before = false);

  // The placement at a pose given by the caller instead of detected: eq. 18's
  // mouth shape unit located in the 8-bit grey frame through that pose; no
  // face box or eyes.
  FaceInitialization PlaceAt(const cv::Mat& gray, const Camera& camera, const Pose& pose) const;

 private:
  // eq. 18: init->mouth_shape (and mouth_model_y) from the lip line found in
  // gray through init->pose (options: locate_mouth).
  void LocateMouth(const cv::Mat& gray, const Camera& camera, FaceInitialization* init) const;
  // *fit (its tilt held) replaced by the fit with its tilt free, or a share
  // of that tilt, by the yaw's gain (options_.turned_gain_from, _full).
  // Whether it was: the points showed a turn.
  bool FitTurn(const CandideModel& model, const std::vector<Eigen::Vector2d>& points, LandmarkFitOptions options,
               LandmarkFit* fit) const;
  // *fit (its tilt held) fitted again with its tilt held at `tilt`'s rx and ry.
  static void FitAtTilt(const CandideModel& model, const std::vector<Eigen::Vector2d>& points,
                        LandmarkFitOptions options, const Pose& tilt, LandmarkFit* fit);
  // One search: a region; the face's expected width there (0: every size)
  // and the width it is reduced to for the face cascade; a re-detection (its
  // face cascade, and its eye search bounded in time) or a first detection;
  // the face's width for the eye cascades (0: full resolution).
  struct Search {
    cv::Rect region;
    double expected_face_px = 0.0;
    int reduced_face_px = 0;
    bool redetection = false;
    int eye_face_px = 0;
    cv::Rect* seen_face = nullptr;  // Given: faces only, the largest's box here, no eyes searched.
    // Without an expected size: the sizes searched (full-frame pixels, 0:
    // min_face_px and no limit) and the reduction (0: to detect_width_px).
    double min_face_px = 0.0, max_face_px = 0.0, reduce = 0.0;
  };
  // One search's faces, in turn, until one shows two eyes: its placement.
  // *face_found tells whether any face was found, with or without eyes.
  std::optional<FaceInitialization> DetectIn(const cv::Mat& gray, const CandideModel& model, const Camera& camera,
                                             const Search& search, bool* face_found);
  struct FaceSearchImage;  // A search's region, reduced for the face cascade.
  FaceSearchImage ReduceForFaces(const cv::Mat& gray, const Search& search) const;
  // The cascade's faces in the image, full-frame boxes, the largest first.
  static std::vector<cv::Rect> FacesIn(const FaceSearchImage& image, cv::CascadeClassifier& cascade);
  // The eyes of a face: the eye cascades in the upper face box, as the
  // search (a first detection or a re-detection) runs them.
  std::optional<EyePair> FindEyes(const cv::Mat& gray, const cv::Rect& face, const Search& search);
  // eq. 14-18: the model placed on the eyes, less the cascade's bias.
  FaceInitialization PlaceOnEyes(const cv::Mat& gray, const CandideModel& model, const Camera& camera,
                                 const cv::Rect& face, const EyePair& eyes) const;
  FaceInitializerOptions options_;
  LandmarkDetector landmarks_;
  std::vector<cv::CascadeClassifier> faces_;
  cv::CascadeClassifier redetect_face_;
  std::vector<cv::CascadeClassifier> eyes_;
};

// eq. 14-17 on two eye centres (image pixels): roll, scale and translation of
// the frontal model whose eye centres land on them. Exposed for tests.
Pose PoseFromEyes(const CandideModel& model, const cv::Point2d& right_eye, const cv::Point2d& left_eye);

// How far apart two sets of the 68 points are: the mean distance over the
// points inside the face (17-67; the jaw line depends on the outline) in
// eye distances of `reference` (the means of its eye corners).
double LandmarkDisagreement(const std::vector<Eigen::Vector2d>& points, const std::vector<Eigen::Vector2d>& reference);

// The distance between the eye centres (the means of each eye's corners) of
// 68 points, pixels.
double LandmarkEyeDistance(const std::vector<Eigen::Vector2d>& points);

// The model's eye centres (subject's right, left): the means of the eye corners.
Eigen::Vector3d ModelRightEye(const CandideModel& model);
Eigen::Vector3d ModelLeftEye(const CandideModel& model);

}  // namespace facetrack
