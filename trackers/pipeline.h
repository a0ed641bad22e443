#pragma once

#include <deque>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include <facetrack/core/camera.h>
#include <facetrack/core/candide_model.h>
#include <facetrack/core/image_scale.h>
#include <facetrack/core/pose.h>
#include <facetrack/solvers/solve_options.h>
#include <facetrack/trackers/eyebrow_tracker.h>
#include <facetrack/trackers/face_initializer.h>
#include <facetrack/trackers/focal_estimator.h>
#include <facetrack/trackers/head_template.h>
#include <facetrack/trackers/landmark_fit.h>
#include <facetrack/trackers/mouth_tracker.h>
#include <facetrack/trackers/optical_flow_tracker.h>
#include <facetrack/trackers/template_tracker.h>

namespace facetrack {

// The placement refined from several frames (docs/placement.md): the
// landmark predictor's points in views of the tracked face after a landmark
// placement, each view's pose fitted to them as the placement was, and the
// placement's roll corrected by the median of the views' against their
// tracked one (MedianRollCorrection); with fit_shape, the face's own shape
// units fitted to the views too, then held until the next placement. Needs the landmark predictor
// (FaceInitializerOptions::use_landmarks); a given start (StartAt) takes no
// views.
struct PlacementViewsOptions {
  // Views of one placement: the placement's frame and the tracked frames
  // after it that qualify. 0: none, the placement as it was. 0 or >= 2.
  int views = 10;
  int every = 3;                // Tracked frames at least between two views. >= 1.
  double max_turn_deg = 20.0;   // A view's yaw and pitch at most this, where the predictor's points are good. > 0.
  double min_confidence = 0.8;  // A view's confidence (FrameResult) at least this. In [0, 1].
  // With fit_shape: an identity leaving the points further than this share
  // of their eye distance (RMS over the views) is not adopted. Without, a
  // view is left out where a placement would refuse its points
  // (FaceInitializerOptions::max_landmark_rms). > 0.
  double max_landmark_rms = 0.12;
  // The shape units fitted to the views too, shared by all (FitIdentity),
  // instead of the placement's. On real faces the mesh's 68 points come
  // nearer the predictor's in later frames; on the synthetic set, whose
  // heads have CANDIDE's mean shape, it costs pose accuracy (docs/placement.md).
  bool fit_shape = false;
  LandmarkFitOptions fit = DefaultFit();
  bool Check(std::string* error) const;
  // Every shape unit but eq. 18's mouth unit, which the lip line gives;
  // Huber's loss at 4 px; the first view's tilt held, as the placement's.
  static LandmarkFitOptions DefaultFit();
};

struct PipelineOptions {
  FaceInitializerOptions init;     // Viola-Jones initialisation (4.2.1).
  OpticalFlowOptions flow;         // Pre-estimation (4.2.2).
  TemplateTrackerOptions templ;    // Refinement (4.2.3).
  MouthTrackerOptions mouth;       // Mouth (4.3.2).
  EyebrowTrackerOptions eyebrows;  // Eyebrows (4.3.3).
  bool use_eyebrows = true;        // Run the eyebrow tracker after the head.
  // Run the mouth tracker after the head. Off by default: it follows the jaw
  // only with an exact pose and mouth shape unit so far (docs/feature_tracking.md).
  bool use_mouth = false;
  bool use_optical_flow = true;        // Ablation: false starts the template from the previous pose.
  bool use_template = true;            // Ablation: false keeps the optical-flow estimate.
  double reproject_motion_px = 10.0;   // 4.2.4: d, re-project the flow points when d_optflow <= d (eq. 36).
  double reproject_sigma_px2 = 100.0;  // 4.2.4: c, ... or when sigma_optflow > c.
  double max_template_error = 0.6;     // The template's ZSSD-N (eq. 26) above which a frame is not acceptable. > 0.
  // A frame above max_template_error is still acceptable when the error
  // over the face's points (FaceZssd(): an occluder's left out) is not, and the template's pose lies within this many
  // pixels of the optical flow's (eq. 36's mean vertex motion, at the working size): two estimates agree, and what the
  // template cannot match is in front of the face. On a low-contrast face a hand that covers a fifth of it lifts eq. 26
  // over 0.6 while the pose holds (docs/robust_fitting.md). 0: eq. 26 alone, the thesis. >= 0.
  double occluded_agreement_px = 1.0;
  int max_bad_frames = 3;        // Consecutive unacceptable frames during fast motion before the head is lost. >= 0.
  // A landmark placement within this many frames of a head loss, where the
  // points read a turn (FaceInitializer::FitTurn), holds the tilt (rx, ry)
  // of the last acceptable frame instead (FaceInitializer::PlaceOnPoints),
  // when that frame's mean vertex motion (eq. 36) was at most
  // reproject_motion_px: a head lost while it hardly moved (an occluder)
  // is still turned about as it was, and the points of a face still partly
  // covered read a turn poorly; one lost in fast motion may have turned on
  // (docs/placement.md, "Re-acquisition: the tilt last tracked"). 0: never. >= 0.
  int reacquire_tilt_frames = 50;
  double smooth_sigma_px = 1.0;  // Gaussian smoothing of the frame for the template, pixels. >= 0.
  // While tracking, the frame is smoothed only within the last face box
  // grown by this share of its size on every side (the template and the
  // feature trackers sample nowhere else). >= 0.25.
  double smooth_region_margin = 0.3;
  // The weight in the head template's fit of the points the tracked
  // expressions move (on triangles of the mouth's and eyebrows' unit
  // vertices in use); they follow the units either way. 1 counts them as
  // the others, 0 leaves them out. Below 1 the feature trackers' errors
  // pull the pose less and the points still hold it (docs/decisions.md,
  // "Expression points weighted", measures the weights). In [0, 1].
  double expression_point_weight = 0.65;
  // The exposure, as a share of the frame interval (not in the thesis). A
  // moving head smears the frame along each feature's motion, over this
  // share of the way it moves from one frame to the next; the feature
  // templates, cut in the placement's frame, carry that frame's smear. The
  // mouth's and the eyebrows' templates and the rectified frame are each
  // blurred by the other's before they are matched (RegionBlur, BlurAlong;
  // docs/decisions.md). 0: no compensation. 0..1.
  double shutter = 0.5;
  // The head template's motion blur on both sides of its fit (not in the
  // thesis; Pipeline::MatchUnderBlur) where the frame the template was cut
  // in was smeared this far or more (its centre's motion to the next
  // frame times the shutter, working pixels): a template cut while the
  // head moved fast carries its smear into every sharp frame after, and
  // the fit leans to match it (a still head's pitch off by 1 to 3 degrees
  // at each standstill). Shorter smears are left alone: the compensation's
  // own error (one line for the whole face, and the shutter a guess) cost
  // more there than it gained (docs/decisions.md). > 0.
  double min_template_blur_px = 4.0;
  // The camera every stage fits with, resolved at the first frame of each
  // size (core/camera.h): a pinhole by default, weak perspective for the
  // thesis's ablation rows. docs/camera.md.
  CameraOptions camera;
  // The face width the per-frame stages work at, whatever the frame's size:
  // where the placed face (1.22 model units times the pose's scale) is
  // wider than 1.25 times this, the frame is reduced around the face
  // (ImageScale) by the half step (1.5, 2, 2.5, ...) that brings the face
  // nearest this width, chosen again at every placement. Every pixel option
  // of the stages is then a pixel of the reduced frame; poses, the camera
  // and every output stay in the frame's pixels. 0: never reduced. 0 or >= 48.
  int working_face_px = 160;
  // The detector (first placement and re-detection) works on the frame
  // reduced by the power of two that leaves it at least this wide (1280 and
  // 1920 px frames by 2, 3840 by 4), its result mapped back; min_face_px and
  // the other detector sizes are then pixels of that reduced frame.
  // 0: never reduced. 0 or >= 320.
  int max_detection_width_px = 640;
  // A pinhole's focal length estimated from the video itself when none is
  // given (camera.fx == 0) and the template stage runs: searched over the
  // key frames of the tracked head once the face has turned enough, and
  // used when it is trusted. On by default: on the synthetic set it takes
  // the mean rotation error from the true start 0.91 -> 0.59 deg, from the
  // detector's 2.07 -> 1.92; its trust does not see a bias the views share
  // (docs/camera.md, "The focal length from the video").
  bool estimate_focal = true;
  FocalEstimatorOptions focal;
  // Drift checks, with the landmark placement (init.use_landmarks;
  // docs/placement.md): every drift_check_every-th tracked frame (0: never,
  // the default: on the synthetic set the re-placements of turned heads
  // cost more than the drift they mend),
  // and within drift_check_soon frames of one whose confidence is below
  // drift_check_confidence, the 68-point predictor runs in the tracked face's
  // box; when the mesh's points are further from its points than
  // max_drift_eye_distances (LandmarkDisagreement) in drift_checks checks
  // in a row, the model is placed again on that frame's points.
  int drift_check_every = 0;              // >= 0.
  int drift_check_soon = 3;               // >= 1.
  double drift_check_confidence = 0.8;    // In [0, 1].
  double max_drift_eye_distances = 0.15;  // > 0.
  int drift_checks = 2;                   // >= 1.
  PlacementViewsOptions views;
  bool Check(std::string* error) const;
};

// What a frame's pose is (FrameResult::status).
enum class FrameStatus {
  kNoPose,    // No acceptable pose: no face found, a poor frame the tracker goes on from, or the head lost and not
              // found again in this frame.
  kTracked,   // Followed from the previous frame (4.2), or placed again by a drift check (`replaced`).
  kPlaced,    // Placed on the face by the detector in this frame: the first placement, or one after a loss
              // (`head_lost` says so).
  kBadFrame,  // Not a frame Track() takes: `error` says why; the tracker's state is as it was.
};

// What one frame gave: its status and pose, how far to trust it, how long
// each stage took and what its solver did.
struct FrameResult {
  int frame = 0;  // 1-based, in the order Track() was called.
  FrameStatus status = FrameStatus::kNoPose;
  bool head_lost = false;  // The tracker lost the head in this frame (4.2.4), whatever it found after.
  std::string error;       // kBadFrame: what is wrong with the frame.
  bool has_pose() const { return status == FrameStatus::kTracked || status == FrameStatus::kPlaced; }
  double confidence = 0.0;  // 0..1: 1 - ZSSD-N / 2, the template's correlation with the frame.
  Pose pose;
  double template_error = 0.0;  // ZSSD-N (eq. 26) of the refined pose.
  double motion_px = 0.0;       // d_optflow (eq. 36).
  bool reprojected = false;     // The flow points were re-projected from the refined pose.
  bool focal_updated = false;   // This frame's focal estimate was trusted: camera() has its focal length from now on.
  bool placement_refined = false;  // This frame refined the placement (the models cut again there).
  bool drift_checked = false;   // The landmarks checked the tracked mesh in this frame (drift_check_every).
  double drift = 0.0;           // That check's LandmarkDisagreement, eye distances.
  bool replaced = false;        // The check re-placed the model on the landmarks (the status stays kTracked).
  Pose drifted_pose;            // With replaced: the tracked pose the check found off,
  Eigen::Matrix3Xd drifted_shape;  // and the model's shape then (model units).
  // This frame's landmarks completed the placement's views
  // (PlacementViewsOptions), and the correction (and identity) fitted to
  // them was adopted: the models made anew from the placement's frame, the
  // pose refined again.
  bool views_adopted = false;
  // With the mouth tracked: eq. 26 over the head template's points about
  // the mouth (MouthSurround) over eq. 26 of the frame (template_error, at
  // least MouthTrackerOptions::cover_error_floor), and whether that took
  // the mouth for covered and held its units (cover_ratio).
  double mouth_cover = 0.0;
  bool mouth_covered = false;
  int flow_points = 0, flow_outliers = 0, template_points = 0, template_outliers = 0;
  SolveSummary flow_summary, template_summary;
  struct Timings {
    double convert_ms = 0, detect_ms = 0, flow_lk_ms = 0, flow_fit_ms = 0, template_ms = 0, mouth_ms = 0,
           eyebrows_ms = 0, total_ms = 0;
    double drift_ms = 0;     // The drift check, and a re-placement it made.
    double views_ms = 0;     // The placement's views (a prediction each) and their fit.
  } timings;
};

// The tracker of the thesis: per frame, optical flow (4.2.2), then template
// (4.2.3), with the switching scheme, head-loss detection and
// re-initialisation of 4.2.4, then the mouth and eyebrow trackers (4.3),
// which deform the model through its animation units. The one holder of
// per-frame state.
class Pipeline {
 public:
  // The pipeline keeps a copy of the model (a few tens of kilobytes), or
  // shares the one given as a shared_ptr (many pipelines, one model). A
  // Pipeline can be moved (into a container, out of a function), not copied:
  // a copy would share its image buffers (cv::Mat) with the original.
  Pipeline(const CandideModel& model, const PipelineOptions& options)
      : Pipeline(std::make_shared<const CandideModel>(model), options) {}
  Pipeline(std::shared_ptr<const CandideModel> model, const PipelineOptions& options);
  Pipeline(Pipeline&&) = default;
  Pipeline& operator=(Pipeline&&) = default;
  Pipeline(const Pipeline&) = delete;
  Pipeline& operator=(const Pipeline&) = delete;

  // Checks the options and loads the cascades; false with a message.
  bool Init(std::string* error);

  // One frame: 8-bit or 16-bit, grey, BGR or BGRA. Frames must keep one size
  // (a change of size restarts the tracker). Any other frame (empty, float,
  // two channels) is refused with FrameStatus::kBadFrame and a message.
  FrameResult Track(const cv::Mat& frame);

  // The mouth's rectified image (eq. 41, CV_32FC1, grey levels) in the last
  // frame tracked, with the expression left out: the mouth as the mouth
  // tracker sees it before explaining it, for pictures. Empty when the mouth
  // is not tracked or the head was not tracked in the last frame.
  cv::Mat NeutralMouthImage() const;
  // Both eyebrows rectified as the eyebrow tracker matches them in the last
  // frame tracked (RenderBrow: with their units, a glasses rim painted
  // out), side by side as in the picture: the subject's right brow on the
  // left. Empty when the eyebrows are not tracked or the head was not
  // tracked in the last frame.
  cv::Mat EyebrowImage() const;

  // Forgets the tracked head (for a cut in the video, or to time
  // re-detection): the next frame runs the detector again, first around
  // where the face was last seen.
  void Restart() { tracking_ = false; }

  // Starts the same input again from its first frame, as a new pipeline
  // would, but keeping what the frames told of the camera and the
  // placement: a trusted focal estimate's focal length stays, and is not
  // estimated again (an untrusted one is searched for anew); a refined
  // placement is made again at its refined pose in its frame. For an
  // offline run that tracks the frames before them again (docs/camera.md).
  void Rewind();

  // Places the model at `pose` in the next frame instead of detecting the
  // face: 4.2.1's roll, scale and position given, eq. 18's mouth shape unit
  // still located in that frame. For a caller with a face detector of its
  // own, and for the evaluation that starts from the ground truth, as the
  // thesis does on the Boston set (5.1.1; docs/head_tracking_results.md).
  // Forgets the tracked head as Restart() does; a later loss re-detects.
  void StartAt(const Pose& pose) {
    start_pose_ = pose;
    tracking_ = false;
  }

  // The model's current shape (identity and expression), for drawing and CSVs.
  const Eigen::Matrix3Xd& shape() const { return shape_; }
  // The animation parameters (alpha of eq. 5), one per model unit; the
  // trackers set the ten of TrackedAnimationUnits in tools/common/csv.h.
  const Eigen::VectorXd& animation() const { return animation_params_; }
  const CandideModel& model() const { return *model_; }
  // The camera of the poses (core/camera.h), valid once a frame was tracked.
  const Camera& camera() const { return input_camera_; }
  // How the frame is reduced for the per-frame stages (working_face_px).
  const ImageScale& working_scale() const { return scale_; }
  // The last focal estimate (not solved until the head has turned enough,
  // and none without a pinhole whose focal length is to be estimated).
  const FocalEstimate& focal_estimate() const { return focal_estimate_; }
  bool estimates_focal() const { return estimating_focal_; }  // The focal length is estimated (not given).
  bool focal_given() const { return options_.camera.fx > 0.0; }  // By the caller (CameraOptions::fx).
  // The last landmark placement's refinement (not refined until the head
  // has turned enough; FocalEstimatorOptions::placement_rounds).
  const PlacementRefinement& placement_refinement() const { return placement_refinement_; }
  bool tracking() const { return tracking_; }

 private:
  // The gain and offset that bring the face's region to the reference
  // light (flow_reference_*), measured where the face was last seen.
  struct FlowGain {
    double alpha = 1.0, beta = 0.0;
    bool apply = false;  // False when the light is unchanged: no copy.
  };
  // Track()'s steps, in order.
  void StartOver(const cv::Size& size);  // A frame of a new size: nothing is tracked.
  bool CanTrack() const;                 // A head to follow from the last frame.
  void PrepareFrame(FlowGain* gain);     // The grey and smoothed frame and the pyramid around the face.
  void TrackHead(const FlowGain& gain, FrameResult* result);  // 4.2.2-4.2.4, then 4.3.
  void Reacquire(FrameResult* result);  // 4.2.1: the head placed (again) in this frame.
  // The working scale (PipelineOptions::working_face_px).
  double ScaleFor(const Pose& frame_pose) const;  // The factor for a face placed at this pose of the frame.
  void SetScale(double factor);                   // frame_size_ and camera_ for it.
  // gray_ holding `region` (working pixels) of this frame, converted now
  // where it was not yet in this frame; the whole frame where it is small.
  void ConvertRegion(const cv::Rect& region);
  cv::Mat DetectionGray(ImageScale* scale);  // The frame as the detector sees it, and how it is reduced.
  // The second pass's placement in refined_placement_'s frame: the
  // landmarks' placement `found` moved to the refined pose and shape (the
  // detector's pixels, `reduced`), eq. 18's lip line located there.
  FaceInitialization AtRefinedPlacement(const FaceInitialization& found, const cv::Mat& gray, const Camera& camera,
                                        const ImageScale& reduced);
  // TrackHead()'s steps.
  struct Refinement {
    Pose pose;
    TemplateResult templ;
    double error = 0.0;      // The error the frame is judged on: eq. 26, or FaceZssd() (occluded_agreement_px).
    bool acceptable = true;  // The template's error is low enough and the pose plausible.
    bool plausible = true;   // The pose is inside the picture and of a size a face can have.
  };
  // 4.2.2: the flow's pose; none where it failed or jumped.
  std::optional<Pose> PreEstimate(OpticalFlowResult* flow, FrameResult* result);
  double MeanMotionPx(const Pose& to, const Pose& from) const;         // eq. 36.
  // 4.2.3 from `estimate`; `from_flow`: the flow's pre-estimate, which may
  // vouch for a frame an occluder covers (occluded_agreement_px).
  // It compares MatchImage() with MatchTemplate().
  Refinement Refine(const Pose& estimate, bool from_flow, FrameResult* result) const;
  // The head template's motion blur on both sides of the fit (not in the
  // thesis; PipelineOptions::shutter, min_template_blur_px): where the
  // template frame's blur is min_template_blur_px or more, the template is
  // sampled from its frame blurred by this frame's blur (the template's
  // centre moving from `from` to `to`; BlurTemplate) and the frame around
  // the face is blurred by the template frame's, so that both carry the
  // same; else the two as they are. The template frame's blur is measured
  // on the first frame after the placement.
  void MatchUnderBlur(const Pose& from, const Pose& to);
  Eigen::Vector2d HeadBlur(const Pose& from, const Pose& to) const;  // Working pixels.
  const cv::Mat& MatchImage() const { return match_blurred_ ? match_image_ : smooth_; }
  const HeadTemplate& MatchTemplate() const { return match_blurred_ ? match_template_ : template_; }
  void Switch(const Refinement& refined, const OpticalFlowResult& flow, FrameResult* result);  // 4.2.4.
  // The frame's pose, face box, next pyramid size, focal estimate.
  void Report(const Refinement& refined, const FlowGain& gain, FrameResult* result);
  // The detector's (or StartAt's) placement in this frame, in the frame's pixels.
  std::optional<FaceInitialization> Detect(FrameResult* result);
  // The model, its templates and the flow's points made anew at a placement.
  // found in working pixels; gray_ is made to hold what the models read.
  bool AdoptPlacement(const FaceInitialization& found, FrameResult* result);
  Eigen::Matrix3Xd NeutralShape() const;  // shape_params_ without an expression.
  // The models (template, mouth, eyebrows) made from `smooth` at `pose` with shape_params_.
  void MakeModels(const cv::Mat& smooth, const Pose& pose);
  // The drift check of a tracked frame (PipelineOptions::drift_check_every).
  void CheckDrift(FrameResult* result);
  // The placement's frame kept (grey and smoothed) where its views or the
  // focal estimate will make the models again from it.
  void KeepPlacementFrame();
  // The placement made again at `placed` from its frame, through camera_:
  // eq. 18's lip line located again, the models cut again; then this
  // frame's pose, turned as the placement was (TrackedFrom), refined by the
  // new template (where that is not acceptable: `fallback`, or the turned
  // pose) and the flow's points put back on the model.
  void PlaceAgain(const Pose& placed, FrameResult* result, const std::optional<Pose>& fallback = std::nullopt);
  // The placement's views (PlacementViewsOptions): the placement's view
  // taken; a tracked frame's view taken when it qualifies; with the last
  // view, the fit, and the models made again at the corrected placement.
  void StartViews(FrameResult* result);
  void TakeView(FrameResult* result);
  bool AddView();  // This frame's predicted points at pose_; false where the predictor found none.
  void AdoptViews(FrameResult* result);
  // The views' tracked poses and their landmarks' (fitted) poses: each
  // fitted as a placement, those a placement would refuse left out (false
  // when more than half are); or, with fit_shape, the identity's fit to all
  // of them (false where it leaves them too far off), with the shape and
  // the placement's frame's pose it gives.
  bool ViewPoses(std::vector<Pose>* tracked, std::vector<Pose>* fitted) const;
  bool ViewIdentity(Eigen::VectorXd* shape, Pose* placed, std::vector<Pose>* tracked, std::vector<Pose>* fitted) const;
  // Takes this tracked frame as a key frame when it has turned far enough
  // from the others; then the focal length is estimated again or, with the
  // focal length given, the placement refined.
  void UpdateKeyFrames(FrameResult* result);
  // The focal length estimated again over the key frames and, when
  // trusted, used (the landmark placement refined with it, the models made
  // again through the new camera); it is estimated no more.
  void UpdateFocalEstimate(const TemplateAt& cut_at, const Eigen::Matrix3Xd& neutral, FrameResult* result);
  // Through the camera given: once the key frames have turned enough, the
  // landmark placement refined (RefinePlacement) and the models made again
  // there where it moved.
  void RefinePlacementThroughCamera(const TemplateAt& cut_at, const Eigen::Matrix3Xd& neutral, FrameResult* result);
  // Whether the models were cut at a turned pose (the landmarks read a
  // turn, FaceInitializer::FitTurn, or a re-acquisition kept the tracked
  // tilt): its refinements search the tilt too (RefinePlacement).
  bool PlacedTurned() const;
  // The refinement reported, and its placement (`placed`, working pixels)
  // kept for Rewind() where it moved; none again for this placement.
  void KeepRefinedPlacement(const PlacementRefinement& refinement, const Pose& placed, FrameResult* result);
  void TrackFeatures(const cv::Mat& smooth, const Pose& previous, FrameResult* result);
  // TrackMouth, unless the mouth is covered (MouthTrackerOptions::
  // cover_ratio): then its units are held, at their values of cover_lookback
  // frames before where the cover starts.
  void TrackMouthUnlessCovered(const cv::Mat& smooth, const Pose& previous, FrameResult* result);
  FlowGain FlowBrightnessGain();
  // The size of the region the Lucas-Kanade pyramids cover for a face box:
  // `current` while it is large enough and not much larger.
  cv::Size FlowRegionSize(const cv::Rect& face, const cv::Size& current) const;
  cv::Rect PlaceFlowRegion(const cv::Rect& face, const cv::Size& size) const;
  // This frame's pyramid (pyramid_, flow_region_) of gray within region.
  void BuildFlowPyramid(const cv::Rect& region, const FlowGain& gain);
  void BuildFlowPyramidForFace(const FlowGain& gain);  // Around last_face_, a fresh size.
  void Smooth(const cv::Rect& region);                 // smooth_ within region (eq. 24's I).
  // The region smoothed for a face box: grown by smooth_region_margin of its size on each side, in the frame.
  cv::Rect SmoothRegion(const cv::Rect& face) const;
  cv::Rect PaddedForSmoothing(const cv::Rect& region) const;  // What Smooth(region) reads of the grey frame.
  void ResetFlowPoints(const Pose& pose);

  std::shared_ptr<const CandideModel> model_;  // Never null.
  PipelineOptions options_;
  FaceInitializer initializer_;
  int mouth_shape_unit_ = -1;
  std::vector<bool> deformable_;  // Per vertex: moved by a tracked unit (for expression_point_weight).
  std::vector<bool> expressive_;  // Per vertex: moved by one of the ten units, tracked or not (the focal search).
  std::vector<bool> mouth_moved_;  // Per vertex: moved by one of the four mouth units (MouthSurround).

  // Per-frame state.
  int frame_ = 0;
  bool tracking_ = false;
  cv::Mat input_;            // The frame Track() was given, during the call (a header, not a copy).
  cv::Size input_size_;      // The frames' size.
  Camera input_camera_;      // options_.camera resolved for input_size_, its focal length estimated later.
  ImageScale scale_;         // The working scale: frame_size_ and camera_ are input_size_'s and input_camera_'s.
  cv::Size frame_size_;      // The working frame's size.
  Camera camera_;            // The working frame's camera.
  cv::Rect converted_;       // What of gray_ holds this frame (working pixels).
  cv::Mat input_gray_, detection_gray_;  // The frame in grey, and reduced for the detector.
  bool estimating_focal_ = false;  // camera_'s focal length is estimated from the video (not given).
  std::vector<FocalKeyFrame> focal_key_frames_;  // Since the models were last cut.
  FocalEstimate focal_estimate_;
  Eigen::VectorXd shape_params_;
  Eigen::VectorXd animation_params_;
  Eigen::Matrix3Xd shape_;
  Pose pose_;
  std::vector<cv::Mat> previous_pyramid_;
  // Buffers kept from frame to frame, so that the steady state allocates no
  // images: the grey frame, this frame's pyramid (the one before the last
  // frame's, rebuilt in place), the frame as float and smoothed.
  cv::Mat gray_;
  cv::Mat work_gray_;  // This frame in grey at the working scale: gray_, or the frame itself (8-bit grey, small).
  cv::Mat roi_gray_;   // A region of the frame in grey, before it is reduced.
  std::vector<cv::Mat> pyramid_;
  cv::Mat flow_matched_;  // The pyramid's region brought to the reference light, when it had to be.
  // Where the pyramids lie in their frames: this frame's (pyramid_) and the
  // previous frame's (previous_pyramid_); of one size while tracking.
  cv::Rect flow_region_, previous_flow_region_;
  cv::Mat gray_float_, smooth_;
  std::vector<Eigen::Vector2d> flow_points_;
  std::vector<bool> flow_active_;
  std::vector<bool> flow_outliers_;
  HeadTemplate template_;
  MouthModel mouth_;
  MouthMatchHistory mouth_history_;  // How well the mouth's parts matched lately (since initialisation).
  std::vector<int> mouth_surround_;  // The template's points about the mouth (MouthSurround).
  // The animation before each of the last uncovered frames' mouth updates
  // (MouthTrackerOptions::cover_lookback).
  std::deque<Eigen::VectorXd> mouth_units_before_;
  EyebrowModel eyebrows_[2];         // The subject's left, right.
  TemplateTrackState template_state_;
  int bad_frames_ = 0;
  std::optional<Pose> start_pose_;  // StartAt()'s pose, until the frame that places the model there.
  int failed_detections_ = 0;       // Detector frames without a face since the last placement (the search schedule).
  int lost_frame_ = -1;             // The frame whose head loss the next placement follows; -1: none (or a new video).
  Pose accepted_pose_;              // The last acceptable frame's pose (bad frames move pose_ on).
  double accepted_motion_px_ = 0.0;  // Its mean vertex motion from the frame before (eq. 36), working pixels.
  int frames_to_drift_check_ = 0;   // Tracked frames until the next drift check.
  int drift_strikes_ = 0;           // Drift checks in a row that found the mesh off the landmarks.
  // The placement's views since it, taken while views_open_; the
  // placement's frame (grey and smoothed, working pixels) to make the
  // models again from.
  std::vector<LandmarkView> views_;
  bool views_open_ = false;
  int frames_to_view_ = 0;
  cv::Mat placement_gray_, placement_smooth_;
  // The motion blur of the frame the head template was cut in (working
  // pixels; none until the frame after it), and this frame's template and
  // frame as the fit compares them (MatchUnderBlur).
  std::optional<Eigen::Vector2d> template_blur_;
  bool match_blurred_ = false;
  HeadTemplate match_template_;
  cv::Mat match_image_;
  Pose placement_pose_;  // Where the models were last cut at, in that frame.
  // The placement's 68 landmarks in that frame (working pixels; none from
  // the eyes or a given start): the mouth's corners are cut there.
  std::vector<Eigen::Vector2d> placement_landmarks_;
  int placement_frame_ = 0;  // The frame (1, 2, ...) the model was last placed in from the detector.
  // A landmark placement refined with the focal estimate
  // (FocalEstimatorOptions::placement_rounds), in the frame's pixels, for
  // Rewind() to place the model there again in the same frame.
  struct RefinedPlacement {
    int frame = 0;
    Pose pose;
    Eigen::VectorXd shape;  // sigma of eq. 5 there.
  };
  std::optional<RefinedPlacement> refined_placement_;
  bool placement_refined_ = false;  // The model was placed at refined_placement_'s pose.
  bool refining_placement_ = false;           // The placement is to be refined once the key frames have turned.
  PlacementRefinement placement_refinement_;  // The last one, in the frame's pixels.
  // A face the last (every-size) try found, its eyes not yet searched for
  // (the detector's pixels).
  cv::Rect seen_face_;
  cv::Rect last_face_;  // The tracked face's box, working pixels.
  // The Viola-Jones box's width per unit of pose scale when the model was
  // last placed: the face's expected box at the current scale.
  double face_box_per_scale_ = 0.0;
  // The face region's grey mean and spread at initialisation: every frame is
  // brought to them before Lucas-Kanade, whose brightness constancy a change
  // of light would break.
  double flow_reference_mean_ = 0.0;
  double flow_reference_std_ = 0.0;
};

}  // namespace facetrack
