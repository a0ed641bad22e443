#include <facetrack/trackers/pipeline.h>

#include <algorithm>
#include <chrono>
#include <cmath>

#include <glog/logging.h>
#include <opencv2/imgproc.hpp>
#include <opencv2/video/tracking.hpp>

#include <facetrack/core/frontal_raster.h>
#include <facetrack/core/image_sampling.h>
#include <facetrack/core/landmarks.h>
#include <facetrack/core/option_check.h>
#include <facetrack/trackers/grey_frame.h>

namespace facetrack {
namespace {

using Clock = std::chrono::steady_clock;

constexpr double kMaxFlowTurnRad = 0.5;  // 29 degrees: more than any head turns in one frame.
// Frames up to this many pixels are converted to grey whole; larger ones
// only around the face, where the stages read.
constexpr int kWholeFramePixels = 640 * 480;

double MsSince(Clock::time_point t0) { return std::chrono::duration<double, std::milli>(Clock::now() - t0).count(); }

// The box of the projected model, for the re-detection's region of interest.
cv::Rect ProjectedBox(const Eigen::Matrix3Xd& shape, const Pose& pose, const Camera& camera) {
  const PoseCamera<double> view(pose.data(), camera);
  double x0 = 1e300, y0 = 1e300, x1 = -1e300, y1 = -1e300;
  for (Eigen::Index i = 0; i < shape.cols(); ++i) {
    const Eigen::Vector2d p = view.Project(shape.col(i));
    x0 = std::min(x0, p.x());
    y0 = std::min(y0, p.y());
    x1 = std::max(x1, p.x());
    y1 = std::max(y1, p.y());
  }
  return cv::Rect(cv::Point(cvFloor(x0), cvFloor(y0)), cv::Point(cvCeil(x1), cvCeil(y1)));
}

// A placement found at one scale, as the same placement at another: the
// pose, the face box, the eyes and the landmarks (frame pixels in between).
FaceInitialization Rescaled(FaceInitialization found, const ImageScale& from, const ImageScale& to) {
  if (from.factor == to.factor) return found;
  found.pose = to.FromFrame(from.ToFrame(found.pose));
  found.face = to.FromFrame(from.ToFrame(found.face));
  auto point = [&](const Eigen::Vector2d& p) { return to.FromFrame(from.ToFrame(p)); };
  const Eigen::Vector2d r = point({found.right_eye.x, found.right_eye.y});
  const Eigen::Vector2d l = point({found.left_eye.x, found.left_eye.y});
  found.right_eye = cv::Point2d(r.x(), r.y());
  found.left_eye = cv::Point2d(l.x(), l.y());
  for (Eigen::Vector2d& p : found.landmarks) p = point(p);
  return found;
}

// A placement's refinement from the working scale to the frame's.
PlacementRefinement InFrame(PlacementRefinement refinement, const ImageScale& scale) {
  refinement.placement = scale.ToFrame(refinement.placement);
  refinement.dx *= scale.factor;
  refinement.dy *= scale.factor;
  return refinement;
}

// The focal estimate's result from the working scale to the frame's.
FocalEstimate InFrame(FocalEstimate estimate, const ImageScale& scale) {
  estimate.fx *= scale.factor;
  for (double& fx : estimate.halves_fx) fx *= scale.factor;
  for (Pose& p : estimate.poses) p = scale.ToFrame(p);
  estimate.placement = InFrame(estimate.placement, scale);
  return estimate;
}

}  // namespace

bool PlacementViewsOptions::Check(std::string* error) const {
  return OptionCheck("placement", error)
             .That(views == 0 || views >= 2, "views must be 0 (none) or >= 2, got " + std::to_string(views))
             .AtLeast("every", every, 1)
             .Above("max_turn_deg", max_turn_deg, 0.0)
             .InRange("min_confidence", min_confidence, 0.0, 1.0)
             .Above("max_landmark_rms", max_landmark_rms, 0.0)
             .ok() &&
         fit.Check(error);
}

LandmarkFitOptions PlacementViewsOptions::DefaultFit() {
  LandmarkFitOptions fit;
  fit.shape_units.erase(std::remove(fit.shape_units.begin(), fit.shape_units.end(), "mouth_vertical_position"),
                        fit.shape_units.end());
  fit.animation_units.clear();  // Each view's expression is the tracked one.
  fit.robust_loss_px = 4.0;     // The placement's: a detector's stray points.
  fit.hold_tilt = true;
  fit.solve.max_iterations = 30;
  return fit;
}

bool PipelineOptions::Check(std::string* error) const {
  return init.Check(error) && flow.Check(error) && templ.Check(error) && mouth.Check(error) && eyebrows.Check(error) &&
         camera.Check(error) && focal.Check(error) && views.Check(error) &&
         OptionCheck("", error)
             .That(use_optical_flow || use_template, "at least one of the optical flow and the template stage must run")
             .AtLeast("reproject_motion_px", reproject_motion_px, 0.0)
             .AtLeast("reproject_sigma_px2", reproject_sigma_px2, 0.0)
             .Above("max_template_error", max_template_error, 0.0)
             .AtLeast("occluded_agreement_px", occluded_agreement_px, 0.0)
             .AtLeast("max_bad_frames", max_bad_frames, 0)
             .AtLeast("reacquire_tilt_frames", reacquire_tilt_frames, 0)
             .InRange("expression_point_weight", expression_point_weight, 0.0, 1.0)
             .InRange("shutter", shutter, 0.0, 1.0)
             .Above("min_template_blur_px", min_template_blur_px, 0.0)
             .InRange("smooth_region_margin", smooth_region_margin, 0.25, 10.0)
             .InRange("smooth_sigma_px", smooth_sigma_px, 0.0, 10.0)
             .AtLeast("drift_check_every", drift_check_every, 0)
             .AtLeast("drift_check_soon", drift_check_soon, 1)
             .AtLeast("drift_checks", drift_checks, 1)
             .Above("max_drift_eye_distances", max_drift_eye_distances, 0.0)
             .InRange("drift_check_confidence", drift_check_confidence, 0.0, 1.0)
             .That(working_face_px == 0 || working_face_px >= 48,
                   "working_face_px must be 0 (never reduced) or >= 48, got " + std::to_string(working_face_px))
             .That(max_detection_width_px == 0 || max_detection_width_px >= 320,
                   "max_detection_width_px must be 0 (never reduced) or >= 320, got " +
                       std::to_string(max_detection_width_px))
             .ok();
}

Pipeline::Pipeline(std::shared_ptr<const CandideModel> shared_model, const PipelineOptions& options)
    : model_(std::move(shared_model)), options_(options) {
  CHECK(model_ != nullptr);
  const CandideModel& model = *model_;
  mouth_shape_unit_ = model.FindShapeUnit("mouth_vertical_position");
  shape_params_ = Eigen::VectorXd::Zero(model.shape_units.size());
  animation_params_ = Eigen::VectorXd::Zero(model.animation_units.size());
  shape_ = model.vertices;
  // The vertices the feature trackers' units move: those tracked, and all
  // ten (what an expression moves, tracked or not, for the focal search).
  std::vector<std::string> brows, mouth;
  for (const char* side : {"l", "r"}) {
    for (const char* part : {"i", "m", "o"}) brows.push_back(std::string("raise_") + side + "_" + part + "_eyebrow");
  }
  for (const char* name : {"upper_lip_raiser", "jaw_drop", "lip_stretcher", "lip_corner_depressor"}) {
    mouth.push_back(name);
  }
  deformable_.assign(model.NumVertices(), false);
  expressive_.assign(model.NumVertices(), false);
  mouth_moved_.assign(model.NumVertices(), false);
  auto mark = [&model](const std::vector<std::string>& units, std::vector<bool>* moved) {
    for (const std::string& name : units) {
      const int u = model.FindAnimationUnit(name);
      if (u < 0) continue;
      for (const auto& [vertex, delta] : model.animation_units[u].displacements) (*moved)[vertex] = true;
    }
  };
  if (options.use_eyebrows) mark(brows, &deformable_);
  if (options.use_mouth) mark(mouth, &deformable_);
  mark(brows, &expressive_);
  mark(mouth, &expressive_);
  mark(mouth, &mouth_moved_);
}

bool Pipeline::Init(std::string* error) {
  if (!options_.Check(error)) return false;
  if (mouth_shape_unit_ < 0) {
    *error = "the model has no 'Mouth vertical position' shape unit";
    return false;
  }
  return initializer_.Load(options_.init, error);
}

void Pipeline::ResetFlowPoints(const Pose& pose) {
  const PoseCamera<double> view(pose.data(), camera_);
  const std::vector<bool> visible =
      VisibleVertices(model_->NumVertices(), model_->triangles,
                      FrontFacingTriangles(shape_, model_->triangles, view.rotation, view.Viewer()));
  flow_points_.resize(model_->NumVertices());
  flow_active_.assign(model_->NumVertices(), false);
  for (int i = 0; i < model_->NumVertices(); ++i) {
    flow_points_[i] = view.Project(shape_.col(i));
    flow_active_[i] =
        visible[i] && InsideImage(flow_points_[i].x(), flow_points_[i].y(), frame_size_.width, frame_size_.height);
  }
}

Pipeline::FlowGain Pipeline::FlowBrightnessGain() {
  FlowGain gain;
  const cv::Rect roi = last_face_ & cv::Rect(0, 0, frame_size_.width, frame_size_.height);
  if (!tracking_ || roi.area() < 64 || !(flow_reference_std_ > 0.0)) return gain;
  ConvertRegion(roi);
  cv::Scalar mean, stddev;
  cv::meanStdDev(work_gray_(roi), mean, stddev);
  if (!(stddev[0] > 1.0)) return gain;
  gain.alpha = flow_reference_std_ / stddev[0];
  gain.beta = flow_reference_mean_ - gain.alpha * mean[0];
  gain.apply = !(std::abs(gain.alpha - 1.0) < 0.03 && std::abs(gain.beta) < 3.0);  // Unchanged light: no copy.
  return gain;
}

cv::Size Pipeline::FlowRegionSize(const cv::Rect& face, const cv::Size& current) const {
  // Room around the face for its motion and for Lucas-Kanade's windows: a
  // third of its size, and at least four windows (docs/decisions.md).
  const int margin = std::max(4 * options_.flow.window_px, std::max(face.width, face.height) / 3);
  auto round16 = [](int v) { return (v + 15) / 16 * 16; };
  const cv::Size needed(std::min(frame_size_.width, round16(face.width + 2 * margin)),
                        std::min(frame_size_.height, round16(face.height + 2 * margin)));
  // The size is kept while it holds what is needed and is not much larger:
  // a new size costs this frame a second pyramid.
  const bool fits = current.width >= needed.width && current.height >= needed.height;
  const bool tight = current.width <= needed.width * 3 / 2 + 16 && current.height <= needed.height * 3 / 2 + 16;
  if (fits && tight) return current;
  return cv::Size(std::min(frame_size_.width, round16(needed.width * 11 / 10)),
                  std::min(frame_size_.height, round16(needed.height * 11 / 10)));
}

cv::Rect Pipeline::PlaceFlowRegion(const cv::Rect& face, const cv::Size& size) const {
  // Centred on the face, inside the frame, its corner on a multiple of
  // 2^levels so that its pyramid's pixels are the whole frame's pyramid's.
  const int align = 1 << options_.flow.pyramid_levels;
  auto place = [align](int centre, int extent, int frame) {
    const int start = std::clamp(centre - extent / 2, 0, frame - extent);
    return start / align * align;
  };
  return cv::Rect(place(face.x + face.width / 2, size.width, frame_size_.width),
                  place(face.y + face.height / 2, size.height, frame_size_.height), size.width, size.height);
}

void Pipeline::BuildFlowPyramid(const cv::Rect& region, const FlowGain& gain) {
  ConvertRegion(region);
  cv::Mat image = work_gray_(region);
  if (gain.apply) {
    image.convertTo(flow_matched_, CV_8U, gain.alpha, gain.beta);
    image = flow_matched_;
  }
  const cv::Size window(options_.flow.window_px, options_.flow.window_px);
  // Level 0 copied, never a view of the grey buffer: that holds the next
  // frame when this pyramid is the previous one.
  cv::buildOpticalFlowPyramid(image, pyramid_, window, options_.flow.pyramid_levels, true, cv::BORDER_REFLECT_101,
                              cv::BORDER_CONSTANT, false);
  flow_region_ = region;
}

void Pipeline::BuildFlowPyramidForFace(const FlowGain& gain) {
  BuildFlowPyramid(PlaceFlowRegion(last_face_, FlowRegionSize(last_face_, cv::Size())), gain);
}

std::optional<FaceInitialization> Pipeline::Detect(FrameResult* result) {
  const auto t0 = Clock::now();
  ImageScale reduced;
  const cv::Mat gray = DetectionGray(&reduced);
  const Camera camera = reduced.FromFrame(input_camera_);
  // Around where the face was last seen (or, after an every-size try that
  // found one, around that face), twice its size, at about its size; the
  // failed tries since decide how thorough (FaceInitializerOptions). In the
  // detector's pixels.
  const bool seen_before = !seen_face_.empty();
  const cv::Rect around = seen_before ? seen_face_ : reduced.FromFrame(scale_.ToFrame(last_face_));
  cv::Rect roi;
  double expected_face_px = 0.0;
  if (!around.empty()) {
    roi = cv::Rect(around.x - around.width / 2, around.y - around.height / 2, around.width * 2, around.height * 2);
    expected_face_px = seen_before ? seen_face_.width
                                   : face_box_per_scale_ * pose_.scale() * scale_.factor / reduced.factor;
  }
  // Soon after a head loss, the tilt last tracked (reacquire_tilt_frames).
  const bool soon_after_loss =
      options_.reacquire_tilt_frames > 0 && lost_frame_ >= 0 && frame_ - lost_frame_ <= options_.reacquire_tilt_frames;
  std::optional<FaceInitialization> found =
      start_pose_ ? initializer_.PlaceAt(gray, camera, reduced.FromFrame(*start_pose_))
                  : initializer_.Place(gray, *model_, camera, roi, expected_face_px, failed_detections_, &seen_face_,
                                       seen_before, soon_after_loss ? &accepted_pose_ : nullptr);
  result->timings.detect_ms += MsSince(t0);
  if (!found) {
    ++failed_detections_;
    return std::nullopt;
  }
  placement_refined_ = refined_placement_ && refined_placement_->frame == frame_;
  if (placement_refined_) found = AtRefinedPlacement(*found, gray, camera, reduced);
  failed_detections_ = 0;
  lost_frame_ = -1;
  seen_face_ = cv::Rect();
  // For a later re-detection's size (a given start has no box: kept as it was).
  if (!start_pose_) face_box_per_scale_ = found->face.width / found->pose.scale();
  start_pose_.reset();
  return Rescaled(*found, reduced, ImageScale());
}

FaceInitialization Pipeline::AtRefinedPlacement(const FaceInitialization& found, const cv::Mat& gray,
                                                const Camera& camera, const ImageScale& reduced) {
  FaceInitialization at = initializer_.PlaceAt(gray, camera, reduced.FromFrame(refined_placement_->pose));
  at.face = found.face;
  at.landmarks = found.landmarks;  // The mouth's corners are cut there.
  at.landmark_rms = found.landmark_rms;
  at.shape = refined_placement_->shape;  // Eq. 18's unit as PlaceAgain located it (and any identity).
  refined_placement_.reset();
  return at;
}

cv::Mat Pipeline::DetectionGray(ImageScale* reduced) {
  const int width = options_.max_detection_width_px;
  // The power of two that leaves the frame at least `width` wide: cv::INTER_AREA's
  // quick case, where a factor of 3 took longer than the search it saves.
  int factor = 1;
  while (width > 0 && input_size_.width / (2 * factor) >= width) factor *= 2;
  reduced->factor = factor;
  const cv::Mat gray = ToGray8(input_, &input_gray_);
  if (!reduced->reduces()) return gray;
  cv::resize(gray(reduced->ToFrame(cv::Rect(cv::Point(), reduced->Reduced(input_size_)))), detection_gray_,
             reduced->Reduced(input_size_), 0, 0, cv::INTER_AREA);
  return detection_gray_;
}

double Pipeline::ScaleFor(const Pose& frame_pose) const {
  if (options_.working_face_px == 0) return 1.0;
  // The half step nearest the face's width over working_face_px; never
  // below 64 pixels a side.
  const double face_px = 2.0 * kModelHalfWidth * frame_pose.scale();
  const double wanted = std::round(2.0 * face_px / options_.working_face_px) / 2.0;
  const double most = std::max(1.0, std::floor(std::min(input_size_.width, input_size_.height) / 64.0));
  return std::clamp(wanted, 1.0, most);
}

void Pipeline::SetScale(double factor) {
  const ImageScale next{factor};
  if (next.factor == scale_.factor) return;
  focal_key_frames_.clear();  // Their frames are of the old scale; a placement follows.
  scale_ = next;
  frame_size_ = scale_.Reduced(input_size_);
  camera_ = scale_.FromFrame(input_camera_);
  converted_ = cv::Rect();
}

void Pipeline::ConvertRegion(const cv::Rect& region) {
  const cv::Rect whole(0, 0, frame_size_.width, frame_size_.height);
  // A small frame whole: it costs little, and its stages read it as before.
  const cv::Rect wanted = input_.total() <= static_cast<size_t>(kWholeFramePixels) ? whole : region & whole;
  if ((wanted & converted_) == wanted) return;
  if (!scale_.reduces() && wanted == whole) {
    work_gray_ = ToGray8(input_, &gray_);
    converted_ = whole;
    return;
  }
  // Sampled between the frame's pixels (a half factor), a region's edge is
  // not as the whole frame's would be: two pixels more on each side, on the
  // grain, so that what the stages read is.
  const int pad = scale_.whole() ? 0 : 2;
  const cv::Rect grown(wanted.x - pad, wanted.y - pad, wanted.width + 2 * pad, wanted.height + 2 * pad);
  const cv::Rect todo = scale_.OnGrain(grown | converted_, whole);
  converted_ = todo;
  gray_.create(frame_size_, CV_8UC1);  // Kept when it has the size: what lies outside todo is not read.
  const cv::Mat grey = ToGray8(input_(scale_.ToFrame(todo)), &roi_gray_);
  cv::Mat target = gray_(todo);
  if (!scale_.reduces()) {
    grey.copyTo(target);
  } else {
    // Whole factors average each block (cv::INTER_AREA is quick for them);
    // half factors sample (INTER_AREA's general case costs five times more).
    cv::resize(grey, target, todo.size(), 0, 0, scale_.whole() ? cv::INTER_AREA : cv::INTER_LINEAR);
  }
  work_gray_ = gray_;
}

bool Pipeline::AdoptPlacement(const FaceInitialization& found, FrameResult* result) {
  // The landmarks' identity, or eq. 18's mouth unit alone.
  if (found.shape.size() == shape_params_.size()) {
    shape_params_ = found.shape;
  } else {
    shape_params_.setZero();
    shape_params_[mouth_shape_unit_] = found.mouth_shape;  // eq. 18
  }
  animation_params_.setZero();
  shape_ = model_->Deform(shape_params_, animation_params_);
  pose_ = accepted_pose_ = found.pose;
  accepted_motion_px_ = 0.0;
  placement_landmarks_ = found.landmarks;
  placement_frame_ = frame_;
  last_face_ = ProjectedBox(shape_, pose_, camera_);
  Smooth(SmoothRegion(last_face_));  // What the new models sample.
  MakeModels(smooth_, pose_);
  mouth_history_ = MouthMatchHistory();
  mouth_units_before_.clear();
  ResetFlowPoints(pose_);
  focal_key_frames_.clear();  // Of the models replaced.
  flow_outliers_.assign(model_->NumVertices(), false);
  bad_frames_ = 0;
  tracking_ = template_.size() >= 20;
  const cv::Rect face_roi = last_face_ & cv::Rect(0, 0, frame_size_.width, frame_size_.height);
  flow_reference_mean_ = flow_reference_std_ = 0.0;
  if (face_roi.area() >= 64) {
    ConvertRegion(face_roi);
    cv::Scalar mean, stddev;
    cv::meanStdDev(work_gray_(face_roi), mean, stddev);
    flow_reference_mean_ = mean[0];
    flow_reference_std_ = stddev[0];
  }
  frames_to_drift_check_ = options_.drift_check_every;
  drift_strikes_ = 0;
  result->pose = pose_;
  result->confidence = tracking_ ? 1.0 : 0.0;
  result->template_points = template_.size();
  const bool views = options_.views.views > 0 && !placement_landmarks_.empty();
  // A landmark placement is refined once the head has turned
  // (FocalEstimatorOptions::placement_rounds), with the focal length where
  // that is estimated, else through the focal length given or estimated
  // before (a pass tracked again). Not one already refined, a given start
  // or the eyes'; nor through the prior's focal length (a wrong one moves
  // the placement to make up for it) or weak perspective (which cannot
  // explain the turned views: the thesis's camera, kept for its ablation).
  const bool known_camera = camera_.pinhole() && (estimating_focal_ || focal_given() || focal_estimate_.trusted);
  refining_placement_ = options_.focal.placement_rounds > 0 && options_.use_template && known_camera &&
                        !placement_landmarks_.empty() && !placement_refined_;
  template_blur_.reset();
  match_blurred_ = false;
  const bool blur = options_.shutter > 0.0 && options_.use_template;  // The template resampled from its frame.
  if (tracking_ && (views || estimating_focal_ || refining_placement_ || blur)) KeepPlacementFrame();
  StartViews(result);
  return tracking_;
}

Eigen::Matrix3Xd Pipeline::NeutralShape() const {
  return model_->Deform(shape_params_, Eigen::VectorXd::Zero(animation_params_.size()));
}

void Pipeline::MakeModels(const cv::Mat& smooth, const Pose& pose) {
  placement_pose_ = pose;
  const Eigen::Matrix3Xd neutral = NeutralShape();
  template_ = ExtractHeadTemplate(smooth, neutral, model_->triangles, pose, camera_, options_.templ.grid, deformable_,
                                  options_.expression_point_weight);
  template_state_ = InitialTemplateState(template_);
  mouth_ = options_.use_mouth
               ? MakeMouthModel(*model_, neutral, smooth, pose, camera_, options_.mouth, placement_landmarks_)
               : MouthModel();
  mouth_surround_ = mouth_.valid ? MouthSurround(mouth_, template_, neutral, model_->triangles, mouth_moved_,
                                                 options_.mouth.surround_margin)
                                 : std::vector<int>();
  for (int side = 0; side < 2; ++side) {
    eyebrows_[side] = options_.use_eyebrows
                          ? MakeEyebrowModel(*model_, neutral, side == 0, smooth, pose, camera_, options_.eyebrows)
                          : EyebrowModel();
  }
}

void Pipeline::StartViews(FrameResult* result) {
  views_.clear();
  views_open_ = false;
  // A refined placement's roll is already the key frames' (the views would
  // move it back towards the predictor's).
  if (!tracking_ || options_.views.views == 0 || placement_landmarks_.empty() || placement_refined_) return;
  const auto t0 = Clock::now();
  views_open_ = AddView();
  frames_to_view_ = options_.views.every;
  result->timings.views_ms += MsSince(t0);
}

void Pipeline::KeepPlacementFrame() {
  // The models take the face as it was placed, with its expression taken
  // for neutral.
  ConvertRegion(SmoothRegion(last_face_));
  placement_gray_ = work_gray_.clone();
  placement_smooth_ = smooth_.clone();
}

void Pipeline::PlaceAgain(const Pose& placed, FrameResult* result, const std::optional<Pose>& fallback) {
  const Pose turned = TrackedFrom(pose_, placement_pose_, placed);  // This frame's start under the new models.
  pose_ = turned;
  shape_params_[mouth_shape_unit_] = initializer_.PlaceAt(placement_gray_, camera_, placed).mouth_shape;  // eq. 18
  // The models are cut again in the placement's frame, whose motion blur
  // the feature trackers measured on the frame after it: not this frame's.
  const std::optional<Eigen::Vector2d> placement_blur[3] = {mouth_.initial_blur, eyebrows_[0].initial_blur,
                                                            eyebrows_[1].initial_blur};
  MakeModels(placement_smooth_, placed);
  mouth_.initial_blur = placement_blur[0];
  eyebrows_[0].initial_blur = placement_blur[1];
  eyebrows_[1].initial_blur = placement_blur[2];
  shape_ = model_->Deform(shape_params_, animation_params_);
  MatchUnderBlur(pose_, pose_);  // The new template, this frame's motion not known to it.
  FrameResult scratch;
  const Refinement refined = Refine(pose_, false, &scratch);
  pose_ = accepted_pose_ = refined.acceptable ? refined.pose : fallback.value_or(turned);
  if (refined.acceptable && options_.use_template) template_state_ = refined.templ.next;
  ResetFlowPoints(pose_);
  focal_key_frames_.clear();  // Of the models replaced.
  last_face_ = ProjectedBox(shape_, pose_, camera_);
  result->pose = pose_;
}

bool Pipeline::AddView() {
  const std::vector<Eigen::Vector2d> mesh =
      ProjectIbug68(shape_, model_->triangles, PoseCamera<double>(pose_.data(), camera_));
  ConvertRegion(SmoothRegion(last_face_));  // Where the predictor reads.
  std::vector<Eigen::Vector2d> seen = initializer_.PredictNear(work_gray_, mesh);
  if (seen.size() != 68) return false;
  views_.push_back({std::move(seen), pose_, animation_params_});
  return true;
}

void Pipeline::TakeView(FrameResult* result) {
  const PlacementViewsOptions& o = options_.views;
  if (--frames_to_view_ > 0) return;
  // A frame that does not qualify: the next one is tried.
  const double max_turn = o.max_turn_deg * kRadiansPerDegree;
  if (std::abs(pose_.rx()) > max_turn || std::abs(pose_.ry()) > max_turn || result->confidence < o.min_confidence) {
    return;
  }
  const auto t0 = Clock::now();
  frames_to_view_ = o.every;
  if (AddView() && static_cast<int>(views_.size()) >= o.views) AdoptViews(result);
  result->timings.views_ms += MsSince(t0);
}

bool Pipeline::ViewPoses(std::vector<Pose>* tracked, std::vector<Pose>* fitted) const {
  LandmarkFitOptions options = options_.init.landmark_fit;
  options.camera = camera_;
  std::vector<LandmarkFit> fits;
  std::string error;
  if (!FitViewPoses(*model_, views_, options, &fits, &error)) {
    LOG(WARNING) << "frame " << frame_ << ": " << error << "; the placement stays as it was";
    return false;
  }
  // A view whose points a placement would refuse is left out.
  for (size_t v = 0; v < views_.size(); ++v) {
    const double eye_distance = std::max(LandmarkEyeDistance(views_[v].landmarks), 1.0);
    if (fits[v].rms_px / eye_distance > options_.init.max_landmark_rms) continue;
    tracked->push_back(views_[v].pose);
    fitted->push_back(fits[v].pose);
  }
  if (2 * fitted->size() >= views_.size()) return true;
  VLOG(1) << "frame " << frame_ << ": " << fitted->size() << " of " << views_.size()
          << " views fit as a placement would; the placement stays as it was";
  return false;
}

bool Pipeline::ViewIdentity(Eigen::VectorXd* shape, Pose* placed, std::vector<Pose>* tracked,
                            std::vector<Pose>* fitted) const {
  LandmarkFitOptions options = options_.views.fit;
  options.camera = camera_;
  IdentityFit fit;
  std::string error;
  if (!FitIdentity(*model_, views_, shape_params_, options, &fit, &error)) {
    LOG(WARNING) << "frame " << frame_ << ": " << error << "; the identity stays as placed";
    return false;
  }
  double eye_distance = 0.0;
  for (const LandmarkView& view : views_) eye_distance += LandmarkEyeDistance(view.landmarks);
  eye_distance = std::max(eye_distance / views_.size(), 1.0);
  if (fit.rms_px > options_.views.max_landmark_rms * eye_distance) {
    VLOG(1) << "frame " << frame_ << ": the identity leaves the views' points " << fit.rms_px / eye_distance
            << " eye distances off (RMS); the identity stays as placed";
    return false;
  }
  *shape = fit.shape;
  *placed = fit.poses.front();  // Its scale and position for the new shape.
  for (const LandmarkView& view : views_) tracked->push_back(view.pose);
  *fitted = fit.poses;
  return true;
}

void Pipeline::AdoptViews(FrameResult* result) {
  views_open_ = false;
  Eigen::VectorXd shape = shape_params_;
  Pose placed = views_.front().pose;
  std::vector<Pose> tracked, fitted;
  if (!(options_.views.fit_shape ? ViewIdentity(&shape, &placed, &tracked, &fitted) : ViewPoses(&tracked, &fitted))) {
    return;
  }
  // The placement made again on its frame with the roll the views give
  // it; this frame's pose refined from the tracked one turned the same
  // way. The expression tracked since stays.
  const double roll = MedianRollCorrection(tracked, fitted);
  VLOG(1) << "frame " << frame_ << ": the placement's roll corrected by " << roll / kRadiansPerDegree << " deg from "
          << fitted.size() << " views";
  placed.params[Pose::kRz] = views_.front().pose.rz() + roll;
  shape_params_ = shape;
  PlaceAgain(placed, result);
  result->views_adopted = true;
}

void Pipeline::UpdateKeyFrames(FrameResult* result) {
  if (!WantsKeyFrame(focal_key_frames_, pose_, options_.focal)) return;
  focal_key_frames_.push_back({pose_, MatchImage().clone()});  // With the template frame's blur.
  const Eigen::Matrix3Xd neutral = NeutralShape();
  const TemplateAt cut_at = [&](const Camera& camera, const Pose& placement) {
    return ExtractHeadTemplate(placement_smooth_, neutral, model_->triangles, placement, camera, options_.templ.grid,
                               expressive_, 0.0);
  };
  if (estimating_focal_) {
    UpdateFocalEstimate(cut_at, neutral, result);
  } else {
    RefinePlacementThroughCamera(cut_at, neutral, result);
  }
}

void Pipeline::UpdateFocalEstimate(const TemplateAt& cut_at, const Eigen::Matrix3Xd& neutral, FrameResult* result) {
  const auto cut = [&](const Camera& camera) { return cut_at(camera, placement_pose_); };
  FocalEstimate estimate = EstimateFocalLength(focal_key_frames_, cut, neutral, model_->triangles, camera_,
                                               frame_size_.width, options_.templ, options_.focal);
  // The landmark placement refined with it (refining_placement_).
  Pose placed = placement_pose_;
  if (refining_placement_) {
    estimate = RefinePlacementAndFocal(estimate, focal_key_frames_, cut_at, neutral, model_->triangles, camera_,
                                       frame_size_.width, options_.templ, options_.focal, &placed, PlacedTurned());
  }
  if (estimate.solved || !focal_estimate_.solved) focal_estimate_ = InFrame(estimate, scale_);  // A solved one is kept.
  if (!estimate.trusted) return;
  // The focal length from now on, the models cut again through it from the
  // placement's frame (at the refined placement), this frame (the last key
  // frame) at its pose in the estimate where the new template does not
  // refine it.
  const double aspect = camera_.fy / camera_.fx;
  camera_.fx = estimate.fx;
  camera_.fy = estimate.fx * aspect;
  input_camera_ = scale_.ToFrame(camera_);
  PlaceAgain(placed, result, estimate.poses.back());
  if (refining_placement_) KeepRefinedPlacement(focal_estimate_.placement, placed, result);
  estimating_focal_ = false;
  result->focal_updated = true;
}

void Pipeline::RefinePlacementThroughCamera(const TemplateAt& cut_at, const Eigen::Matrix3Xd& neutral,
                                            FrameResult* result) {
  const FocalEstimatorOptions& o = options_.focal;
  if (!EnoughTurn(focal_key_frames_, o)) return;
  PlacementRefinement refined = RefinePlacement(focal_key_frames_, cut_at, neutral, model_->triangles, camera_,
                                                placement_pose_, options_.templ, o, PlacedTurned());
  // Where the key frames do not match the template even there, the model
  // does not explain the views (a turn the placement missed, glasses, an
  // expression): as for a focal estimate, nothing is taken from them.
  refined.refined = refined.refined && refined.after <= o.max_template_error;
  if (refined.refined) PlaceAgain(refined.placement, result);
  KeepRefinedPlacement(InFrame(refined, scale_), refined.placement, result);
}

bool Pipeline::PlacedTurned() const { return placement_pose_.rx() != 0.0 || placement_pose_.ry() != 0.0; }

void Pipeline::KeepRefinedPlacement(const PlacementRefinement& refinement, const Pose& placed, FrameResult* result) {
  placement_refinement_ = refinement;
  refining_placement_ = false;  // Once a placement.
  if (!refinement.refined) return;
  // Rewind() places the model there again, in the same frame.
  refined_placement_ = {placement_frame_, scale_.ToFrame(placed), shape_params_};
  result->placement_refined = true;
}

void Pipeline::CheckDrift(FrameResult* result) {
  if (result->confidence < options_.drift_check_confidence) {
    frames_to_drift_check_ = std::min(frames_to_drift_check_, options_.drift_check_soon);
  }
  if (--frames_to_drift_check_ > 0) return;
  frames_to_drift_check_ = options_.drift_check_every;
  const auto t0 = Clock::now();
  const std::vector<Eigen::Vector2d> mesh =
      ProjectIbug68(shape_, model_->triangles, PoseCamera<double>(pose_.data(), camera_));
  ConvertRegion(SmoothRegion(last_face_));  // Where the predictor reads.
  const std::vector<Eigen::Vector2d> seen = initializer_.PredictNear(work_gray_, mesh);
  result->drift_checked = true;
  result->drift = LandmarkDisagreement(mesh, seen);
  drift_strikes_ = result->drift > options_.max_drift_eye_distances ? drift_strikes_ + 1 : 0;
  if (drift_strikes_ >= options_.drift_checks) {
    // Placed again on this frame's points, from the tracked pose.
    result->drifted_pose = pose_;
    result->drifted_shape = shape_;
    if (const std::optional<FaceInitialization> found =
            initializer_.PlaceOnPoints(work_gray_, *model_, camera_, seen, last_face_, &pose_)) {
      placement_refined_ = false;  // The landmarks' own placement.
      result->replaced = AdoptPlacement(*found, result);
      result->head_lost = !result->replaced;
      if (!result->replaced) result->status = FrameStatus::kNoPose;
    }
    drift_strikes_ = 0;
  }
  result->timings.drift_ms = MsSince(t0);
}

cv::Mat Pipeline::NeutralMouthImage() const {
  if (!mouth_.valid || !tracking_ || smooth_.empty()) return cv::Mat();
  cv::Mat rectified, mask;
  mouth_.region.Render(smooth_, NeutralShape(), model_->triangles, pose_, camera_, &rectified, &mask);
  return rectified;
}

cv::Mat Pipeline::EyebrowImage() const {
  if (!eyebrows_[0].valid || !eyebrows_[1].valid || !tracking_ || smooth_.empty()) return cv::Mat();
  cv::Mat both;
  cv::hconcat(RenderBrow(eyebrows_[1], *model_, shape_params_, smooth_, pose_, camera_, options_.eyebrows,
                         animation_params_),
              RenderBrow(eyebrows_[0], *model_, shape_params_, smooth_, pose_, camera_, options_.eyebrows,
                         animation_params_),
              both);
  return both;
}

void Pipeline::TrackMouthUnlessCovered(const cv::Mat& smooth, const Pose& previous, FrameResult* result) {
  const MouthTrackerOptions& o = options_.mouth;
  // How the template's points about the mouth match, against how the
  // face's do (MouthTrackerOptions::cover_ratio).
  const PartMatch surround = MatchOver(MatchImage(), MatchTemplate(), shape_, model_->triangles, mouth_surround_, pose_,
                                       template_state_.depth_gain, camera_);
  result->mouth_cover = surround.zssd / std::max(result->template_error, o.cover_error_floor);
  result->mouth_covered = result->mouth_cover > o.cover_floor && result->mouth_cover > mouth_history_.CoverAbove();
  mouth_history_.AddCover(result->mouth_cover, o);
  if (result->mouth_covered) {
    // Covered since this frame: the updates of the frames the occluder
    // reached the mouth in before it was seen are taken back.
    if (!mouth_units_before_.empty()) {
      for (int unit : {mouth_.au_upper, mouth_.au_jaw, mouth_.au_stretch, mouth_.au_depress}) {
        animation_params_[unit] = mouth_units_before_.front()[unit];
      }
    }
    mouth_units_before_.clear();
    return;
  }
  mouth_units_before_.push_back(animation_params_);
  while (static_cast<int>(mouth_units_before_.size()) > o.cover_lookback) mouth_units_before_.pop_front();
  // The frame's motion blur at the mouth, from its motion since the last
  // frame; the first frame after the placement gives the placement frame's
  // too.
  const Eigen::Vector2d blur = MouthBlur(mouth_, shape_, previous, pose_, camera_, options_.shutter);
  if (!mouth_.initial_blur) mouth_.initial_blur = blur;
  TrackMouth(mouth_, *model_, shape_params_, smooth, pose_, camera_, blur, surround.gain, o, &animation_params_,
             &mouth_history_);
}

void Pipeline::TrackFeatures(const cv::Mat& smooth, const Pose& previous, FrameResult* result) {
  auto t0 = Clock::now();
  if (mouth_.valid) TrackMouthUnlessCovered(smooth, previous, result);
  result->timings.mouth_ms = MsSince(t0);
  t0 = Clock::now();
  for (EyebrowModel& brow : eyebrows_) {
    if (!brow.valid) continue;
    // As the mouth's: the first frame after the placement gives the placement frame's blur too.
    const Eigen::Vector2d blur = EyebrowBlur(brow, shape_, previous, pose_, camera_, options_.shutter);
    if (!brow.initial_blur) brow.initial_blur = blur;
    TrackEyebrow(brow, *model_, shape_params_, smooth, pose_, camera_, blur, options_.eyebrows, &animation_params_);
  }
  result->timings.eyebrows_ms = MsSince(t0);
  shape_ = model_->Deform(shape_params_, animation_params_);
}

void Pipeline::Smooth(const cv::Rect& region) {
  if (smooth_.size() != frame_size_) {
    gray_float_.create(frame_size_, CV_32F);
    smooth_.create(frame_size_, CV_32F);
    smooth_.setTo(0.0f);
  }
  const cv::Rect padded = PaddedForSmoothing(region);
  ConvertRegion(padded);
  work_gray_(padded).convertTo(gray_float_(padded), CV_32F);
  if (options_.smooth_sigma_px > 0.0) {
    cv::GaussianBlur(gray_float_(region), smooth_(region), cv::Size(0, 0), options_.smooth_sigma_px);
  } else {
    gray_float_(region).copyTo(smooth_(region));
  }
}

cv::Rect Pipeline::PaddedForSmoothing(const cv::Rect& region) const {
  // The float copy reaches past the region by the blur's radius, so that the
  // region's blur is the whole frame's blur there (the filter reads the
  // pixels around a sub-image as its border).
  const int radius = static_cast<int>(std::ceil(4.0 * options_.smooth_sigma_px)) + 1;
  const cv::Rect whole(0, 0, frame_size_.width, frame_size_.height);
  return cv::Rect(region.x - radius, region.y - radius, region.width + 2 * radius, region.height + 2 * radius) & whole;
}

cv::Rect Pipeline::SmoothRegion(const cv::Rect& face) const {
  const cv::Rect whole(0, 0, frame_size_.width, frame_size_.height);
  const int margin = static_cast<int>(options_.smooth_region_margin * std::max(face.width, face.height));
  const cv::Rect region =
      cv::Rect(face.x - margin, face.y - margin, face.width + 2 * margin, face.height + 2 * margin) & whole;
  return region.area() > 0 ? region : whole;
}

void Pipeline::StartOver(const cv::Size& size) {
  tracking_ = false;
  previous_pyramid_.clear();
  pyramid_.clear();
  last_face_ = cv::Rect();
  seen_face_ = cv::Rect();
  failed_detections_ = 0;
  lost_frame_ = -1;
  input_size_ = size;
  input_camera_ = options_.camera.Resolve(size.width, size.height);
  scale_ = ImageScale();
  frame_size_ = size;
  camera_ = input_camera_;
  converted_ = cv::Rect();
  estimating_focal_ = options_.estimate_focal && camera_.pinhole() && !focal_given() && options_.use_template;
  focal_key_frames_.clear();
  refined_placement_.reset();
  refining_placement_ = false;
  placement_refinement_ = PlacementRefinement();
  focal_estimate_ = FocalEstimate();
}

void Pipeline::Rewind() {
  frame_ = 0;
  if (input_size_.area() == 0) return;  // No frame yet: nothing to forget.
  const bool learnt = !estimating_focal_ && focal_estimate_.trusted;
  const Camera camera = input_camera_;
  const FocalEstimate estimate = focal_estimate_;
  const std::optional<RefinedPlacement> refined = refined_placement_;
  const PlacementRefinement refinement = placement_refinement_;
  StartOver(input_size_);
  refined_placement_ = refined;
  placement_refinement_ = refinement;  // What the run reports.
  if (!learnt) return;
  input_camera_ = camera_ = camera;  // StartOver left the scale at 1.
  estimating_focal_ = false;
  focal_estimate_ = estimate;  // What the run reports.
}

bool Pipeline::CanTrack() const { return tracking_ && !(options_.use_optical_flow && previous_pyramid_.empty()); }

void Pipeline::PrepareFrame(FlowGain* gain) {
  // The smoothed float frame the template and the feature trackers sample,
  // made anew only around the face, where they sample: while tracking,
  // around the last face; when not, by AdoptPlacement() around the face it
  // places. The grey frame is converted once, where these read.
  const cv::Rect flow_region = PlaceFlowRegion(last_face_, previous_flow_region_.size());
  ConvertRegion(PaddedForSmoothing(SmoothRegion(last_face_)) | (options_.use_optical_flow ? flow_region : cv::Rect()));
  Smooth(SmoothRegion(last_face_));
  // This frame's pyramid, built into the buffers of the frame before the
  // last: of a region around the face of the previous pyramid's size (the
  // two of a pair must be of one size), brought to the reference light.
  *gain = options_.use_optical_flow ? FlowBrightnessGain() : FlowGain();
  if (options_.use_optical_flow) BuildFlowPyramid(flow_region, *gain);
}

std::optional<Pose> Pipeline::PreEstimate(OpticalFlowResult* flow, FrameResult* result) {
  *flow = TrackOpticalFlow(previous_pyramid_, pyramid_, flow_points_, flow_active_, flow_outliers_, shape_, pose_,
                           camera_, options_.flow, previous_flow_region_.tl(), flow_region_.tl());
  result->timings.flow_lk_ms = flow->flow_ms;
  result->timings.flow_fit_ms = flow->fit_ms;
  result->flow_summary = flow->summary;
  result->flow_points = flow->points_used;
  result->flow_outliers = flow->points_dropped;
  // A pre-estimate that jumps further than a head can move between two
  // frames (flow broken by a cut, a flash, an occluder) is not used.
  const Pose& p = flow->pose;
  const bool sane = std::abs(p.rx() - pose_.rx()) < kMaxFlowTurnRad &&
                    std::abs(p.ry() - pose_.ry()) < kMaxFlowTurnRad &&
                    std::abs(p.rz() - pose_.rz()) < kMaxFlowTurnRad && p.scale() > 0.7 * pose_.scale() &&
                    p.scale() < 1.4 * pose_.scale();
  if (flow->ok && sane) return p;
  return std::nullopt;
}

double Pipeline::MeanMotionPx(const Pose& to, const Pose& from) const {
  const PoseCamera<double> a(to.data(), camera_), b(from.data(), camera_);
  double sum = 0.0;
  for (int i = 0; i < model_->NumVertices(); ++i) sum += (a.Project(shape_.col(i)) - b.Project(shape_.col(i))).norm();
  return sum / model_->NumVertices();
}

Eigen::Vector2d Pipeline::HeadBlur(const Pose& from, const Pose& to) const {
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();
  for (const Eigen::Vector3d& p : TemplatePoints(template_, shape_, model_->triangles)) centre += p;
  centre /= std::max(1, template_.size());
  const PoseCamera<double> before(from.data(), camera_), now(to.data(), camera_);
  return options_.shutter * (now.Project(centre) - before.Project(centre));
}

void Pipeline::MatchUnderBlur(const Pose& from, const Pose& to) {
  match_blurred_ = false;
  if (options_.shutter <= 0.0 || !options_.use_template || placement_smooth_.empty()) return;
  if (!template_blur_) template_blur_ = HeadBlur(from, to);
  if (!(template_blur_->norm() >= options_.min_template_blur_px)) return;
  match_template_ = BlurTemplate(template_, placement_smooth_, HeadBlur(from, to));
  BlurAlongInto(smooth_, *template_blur_, SmoothRegion(last_face_), &match_image_);
  match_blurred_ = true;
}

Pipeline::Refinement Pipeline::Refine(const Pose& estimate, bool from_flow, FrameResult* result) const {
  Refinement r;
  r.pose = estimate;
  if (options_.use_template) {
    const auto t0 = Clock::now();
    const std::vector<Eigen::Vector3d> points = TemplatePoints(template_, shape_, model_->triangles);
    r.templ = RefinePose(MatchImage(), MatchTemplate(), points, template_state_, estimate, camera_, options_.templ);
    result->timings.template_ms = MsSince(t0);
    result->template_summary = r.templ.summary;
    result->template_error = r.templ.zssd;
    result->template_points = r.templ.points_used;
    result->template_outliers = template_.size() - r.templ.points_used;
    // The thesis's test; above its threshold, the face's points where the flow agrees.
    r.error = r.templ.zssd;
    if (r.error > options_.max_template_error && from_flow &&
        MeanMotionPx(r.templ.pose, estimate) <= options_.occluded_agreement_px) {
      r.error = FaceZssd(MatchImage(), MatchTemplate(), points, template_state_, r.templ, camera_, options_.templ);
    }
    r.acceptable = r.templ.summary.usable && r.error <= options_.max_template_error;
    r.pose = r.templ.pose;
  }
  // A pose that leaves the picture or shrinks to nothing is lost whatever the error says.
  const cv::Size& f = frame_size_;
  r.plausible = r.pose.scale() > 5.0 && r.pose.scale() < 4.0 * std::max(f.width, f.height) &&
                r.pose.tx() > -0.5 * f.width && r.pose.tx() < 1.5 * f.width && r.pose.ty() > -0.5 * f.height &&
                r.pose.ty() < 1.5 * f.height;
  r.acceptable = r.acceptable && r.plausible;
  return r;
}

void Pipeline::Switch(const Refinement& refined, const OpticalFlowResult& flow, FrameResult* result) {
  if (refined.acceptable) {
    bad_frames_ = 0;
    pose_ = accepted_pose_ = refined.pose;
    if (options_.use_template) template_state_ = refined.templ.next;
    const bool slow = result->motion_px <= options_.reproject_motion_px;
    const bool scattered = options_.use_optical_flow && flow.sigma_sq_distance > options_.reproject_sigma_px2;
    if (!options_.use_optical_flow || !options_.use_template || slow || scattered) {
      ResetFlowPoints(pose_);
      result->reprojected = true;
    }
  } else {
    ++bad_frames_;
    // Fast motion may excuse a few poor frames; slow motion does not.
    if (!refined.plausible || result->motion_px < options_.reproject_motion_px ||
        bad_frames_ > options_.max_bad_frames) {
      tracking_ = false;
      result->head_lost = true;
      // A head lost while it hardly moved (an occluder, the light) is still
      // turned as it was; one lost in fast motion may have turned on.
      if (accepted_motion_px_ <= options_.reproject_motion_px) lost_frame_ = frame_;
    } else {
      pose_ = refined.pose;  // Kept to go on from, but not reported: the frame is not acceptable.
    }
  }
  if (!options_.use_optical_flow) return;
  if (tracking_ && !result->reprojected) {
    // Keep following the flow's points; those it lost are dropped.
    for (int i = 0; i < model_->NumVertices(); ++i) {
      if (flow.tracked_ok[i]) {
        flow_points_[i] = flow.tracked[i];
      } else {
        flow_active_[i] = false;
      }
    }
  }
  flow_outliers_ = flow.outliers_next;
}

void Pipeline::Report(const Refinement& refined, const FlowGain& gain, FrameResult* result) {
  result->status = refined.acceptable ? FrameStatus::kTracked : FrameStatus::kNoPose;
  result->pose = pose_;
  result->confidence = !refined.acceptable     ? 0.0
                       : options_.use_template ? std::clamp(1.0 - refined.error / 2.0, 0.0, 1.0)
                                               : 1.0;
  last_face_ = ProjectedBox(shape_, pose_, camera_);
  // The next pair's pyramids need a region of another size: this frame's
  // pyramid made anew at it.
  if (options_.use_optical_flow) {
    const cv::Size next = FlowRegionSize(last_face_, flow_region_.size());
    if (next != flow_region_.size()) BuildFlowPyramid(PlaceFlowRegion(last_face_, next), gain);
  }
  if (refined.acceptable && (estimating_focal_ || refining_placement_)) UpdateKeyFrames(result);
}

void Pipeline::Reacquire(FrameResult* result) {
  const std::optional<FaceInitialization> found = Detect(result);
  if (!found) return;
  // The working scale for the face found, then the models at it.
  SetScale(ScaleFor(found->pose));
  if (!AdoptPlacement(Rescaled(*found, ImageScale(), scale_), result)) return;
  result->status = FrameStatus::kPlaced;
  // The pyramid of a new placement: this frame as it is, the new reference light.
  if (options_.use_optical_flow) BuildFlowPyramidForFace(FlowGain());
}

void Pipeline::TrackHead(const FlowGain& gain, FrameResult* result) {
  const Pose previous = pose_;
  OpticalFlowResult flow;
  const std::optional<Pose> from_flow = options_.use_optical_flow ? PreEstimate(&flow, result) : std::nullopt;
  const Pose estimate = from_flow.value_or(pose_);                             // 1. (4.2.2)
  result->motion_px = MeanMotionPx(estimate, previous);                        // eq. 36
  MatchUnderBlur(previous, estimate);
  const Refinement refined = Refine(estimate, from_flow.has_value(), result);  // 2. (4.2.3)
  if (refined.acceptable) accepted_motion_px_ = MeanMotionPx(refined.pose, previous);
  Switch(refined, flow, result);                         // 3. (4.2.4)
  result->motion_px *= scale_.factor;                    // Reported in the frame's pixels.
  if (!tracking_) {
    Reacquire(result);  // Lost: the head searched for again in this same frame.
    return;
  }
  Report(refined, gain, result);
  // 4. The feature trackers (section 4.3), on the frames the head is tracked in.
  if (refined.acceptable && (options_.use_mouth || options_.use_eyebrows)) TrackFeatures(smooth_, previous, result);
  // 5. A view of the face for the placement, and with the last, its correction.
  if (views_open_ && refined.acceptable) TakeView(result);
  // 6. The landmarks' drift check.
  if (initializer_.uses_landmarks() && options_.drift_check_every > 0) CheckDrift(result);
}

FrameResult Pipeline::Track(const cv::Mat& frame) {
  const auto t_start = Clock::now();
  FrameResult result;
  result.frame = ++frame_;
  result.error = FrameProblem(frame);
  if (!result.error.empty()) {
    result.status = FrameStatus::kBadFrame;
    return result;
  }
  if (frame.size() != input_size_) StartOver(frame.size());
  input_ = frame;
  converted_ = cv::Rect();
  if (CanTrack()) {
    const auto t0 = Clock::now();
    FlowGain gain;
    PrepareFrame(&gain);
    result.timings.convert_ms = MsSince(t0);
    TrackHead(gain, &result);
  } else {
    Reacquire(&result);
  }
  if (options_.use_optical_flow) {
    std::swap(previous_pyramid_, pyramid_);
    previous_flow_region_ = flow_region_;
  }
  // The frame's pixels for the caller; the frame is not held past the call.
  result.pose = scale_.ToFrame(result.pose);
  result.drifted_pose = scale_.ToFrame(result.drifted_pose);
  input_ = cv::Mat();
  work_gray_ = cv::Mat();
  result.timings.total_ms = MsSince(t_start);
  return result;
}

}  // namespace facetrack
