// The pipeline's stage options as flags, for every tool that runs the
// pipeline (facetrack-track, facetrack-bench): defined once, here.
#include <facetrack/tools/track/pipeline_flags.h>

#include <gflags/gflags.h>

#include <cstdio>
#include <filesystem>

#include <opencv2/core.hpp>

#include <facetrack/tools/common/csv.h>

// Stage options (trackers/pipeline.h and the stage headers say what each means).
DEFINE_bool(optical_flow, true,
            "Estimate each frame's motion from Lucas-Kanade points before the template refines it (false: the "
            "template starts from the last frame's pose, the ablation of the thesis's tables 6 and 7).");
DEFINE_bool(template_refinement, true,
            "Refine the pose against the face's appearance in the first frame (false: the optical flow's pose).");
DEFINE_bool(eyebrows, true, "Track the eyebrows (the au_raise_* columns).");
DEFINE_bool(mouth, false,
            "Track the mouth (the four mouth au_* columns). Experimental: docs/feature_tracking.md says how well.");
DEFINE_double(expression_point_weight, 0.65,
              "Weight in the head pose fit of the template points the tracked expressions move (0..1; 0 leaves "
              "them out, 1 counts them as the rest).");
DEFINE_bool(flow_outliers, true,
            "Leave out of each frame's motion the points that moved unlike the head in the frame before (occluded "
            "or lost; the thesis's eq. 23).");
DEFINE_bool(template_outliers, true,
            "Leave out of the template fit the points that matched far worse than the rest in the frame before "
            "(occluded; eq. 33-35).");
DEFINE_double(template_face_mads, 2.0,
              "The template's error over the face's points: those that match within this many robust standard "
              "deviations of the typical point, an occluder's left out; a frame is judged on it where the first "
              "error is too high and the optical flow agrees (--occluded_agreement_px; 0: every point).");
DEFINE_double(template_normalization_mads, 5.0,
              "The light and contrast the template fit starts from, measured over the points that match within this "
              "many robust standard deviations of the typical point (0: over every point, the thesis).");
DEFINE_double(occluded_agreement_px, 1.0,
              "A frame whose template error is too high (--max_template_error) is still tracked when the error over "
              "the face's points (--template_face_mads) is not and the template's pose lies within this many "
              "pixels of the optical flow's (mean vertex motion): an occluder, not a lost head (0: never; the "
              "thesis; docs/robust_fitting.md).");
DEFINE_string(template_normalization, "start",
              "How the template fit takes the light of the frame: start (measured in this frame where the fit "
              "starts, a change of contrast included) or previous (taken from the frame before, the thesis's eq. "
              "30: fails on a sudden change of light).");
DEFINE_string(flow_residual, "per_point",
              "Optical-flow pose fit: per_point (each point's distance, through --flow_loss) or summed (the thesis's "
              "eq. 20: one sum of distances, least squares).");
DEFINE_string(flow_loss, "cauchy",
              "Robust loss on each optical-flow point's distance: cauchy, geman_mcclure, or none (least squares, as "
              "the thesis). docs/robust_fitting.md.");
DEFINE_double(flow_loss_px, 0.5, "Where --flow_loss leaves least squares: a distance in pixels.");
DEFINE_string(template_loss, "geman_mcclure",
              "Robust loss on each template point's intensity difference: geman_mcclure (a point that differs a lot, "
              "as an occluder does, stops pulling), cauchy, or none (least squares, as the thesis). "
              "docs/robust_fitting.md.");
DEFINE_double(template_loss_contrast, 0.25,
              "Where --template_loss leaves least squares: an intensity difference, as a share of the template's "
              "own intensity spread (its standard deviation).");
DEFINE_int32(grid_step_px, 8,
             "Spacing of the template's points on the face, pixels in the first frame (smaller: more points, "
             "slower).");
DEFINE_double(min_grid_step, 0.06,
              "The least spacing of the template's points, model units: it caps their count (about 460) on large "
              "faces (0: no cap).");
DEFINE_int32(working_face_px, 160,
             "The face width, pixels, the per-frame stages work at: where the face is wider than 1.25 times this "
             "(an HD webcam's), the frame is reduced around it by the half step (1.5, 2, 2.5, ...) that brings it "
             "nearest; poses and outputs stay in the frame's pixels (0: never reduced; docs/performance.md).");
DEFINE_int32(max_detection_width_px, 640,
             "The detector works on the frame reduced by the power of two that leaves it at least this wide (1280 "
             "and 1920 by 2), its result mapped back; --min_face_px is then in pixels of that frame (0: never "
             "reduced).");
DEFINE_int32(flow_window_px, 13, "Lucas-Kanade window, pixels (odd).");
DEFINE_int32(flow_levels, 3, "Lucas-Kanade pyramid levels above the frame (more: faster motion followed).");
DEFINE_int32(flow_iterations, 10, "Most solver iterations of each frame's motion estimate (the thesis: 10).");
DEFINE_int32(template_iterations, 10, "Most solver iterations of each frame's template fit (the thesis: 10).");
DEFINE_double(template_tolerance, 1e-4,
              "Template solve: stop when an iteration lowers the cost by less than this share of it.");
DEFINE_double(max_template_error, 0.6,
              "A frame whose template mismatch (ZSSD-N, 0 perfect, 2 uncorrelated) is above this has no pose; a "
              "slow head is then taken for lost and searched for again (section 4.2.4).");
DEFINE_double(reproject_motion_px, 10.0,
              "Lucas-Kanade's points are put back on the model's vertices after a frame in which the head moved "
              "less than this, pixels on average (4.2.4's d).");
DEFINE_double(reproject_sigma_px2, 100.0,
              "... or in which the points' squared distances from the model spread more than this, pixels squared "
              "(4.2.4's c).");
DEFINE_double(outlier_sigma, 1.0,
              "A template point is left out of the next frame when its squared mismatch is above this many times "
              "the spread of all the points' (eq. 33-35; the thesis: 1).");
DEFINE_double(flow_outlier_c, 2.0,
              "A Lucas-Kanade point is left out when its squared distance from the model is more than this many "
              "standard deviations from the median (eq. 23's c; the thesis: 2).");
DEFINE_string(init, "default",
              "How the model is placed on the face: landmarks (dlib's 68 points and a fit of pose and shape, "
              "docs/placement.md), viola_jones (the thesis's eyes, eq. 14-18), or default: landmarks where this "
              "build has dlib.");
DEFINE_string(landmark_model, facetrack::kDefaultLandmarkModel,
              "dlib's 68-point shape predictor (Debian package libdlib-data), for --init=landmarks.");
DEFINE_double(confirm_score, -0.8,
              "With --init=landmarks: the lowest score of dlib's face detector that confirms a cascade's face (dlib's "
              "own threshold is 0; lower finds faces that look less like its training faces, and more false ones; "
              "docs/placement.md).");
DEFINE_bool(placement_turn, true,
            "With --init=landmarks: where the first frame's points (or those after a loss) show the head clearly "
            "turned, place the model turned (docs/placement.md, \"A turned face\"); false: always frontal, as "
            "eq. 14-17.");
DEFINE_int32(reacquire_tilt_frames, 50,
             "With --init=landmarks: a placement within this many frames of a head lost while it hardly moved keeps "
             "the tilt (pitch and yaw) last tracked where the points read a turn (0: never; docs/placement.md, "
             "\"Re-acquisition\").");
DEFINE_int32(drift_check_every, 0,
             "With --init=landmarks: check the tracked mesh against the landmarks every this many frames, and place "
             "it again when it has drifted (0: never; experimental, docs/placement.md).");
DEFINE_double(drift_threshold, 0.15,
              "A drift check finds the mesh off when its 68 points are this far from the landmarks on average, in "
              "eye distances.");
DEFINE_int32(placement_views, 10,
             "With --init=landmarks: correct each placement's roll by the median of what the landmarks of this "
             "many tracked frames after it say of it, then track on from the corrected placement (0: the placement as "
             "it is; docs/placement.md).");
DEFINE_int32(placement_every, 3, "Tracked frames at least between two views of --placement_views.");
DEFINE_bool(identity, false,
            "With --placement_views: also fit the face's shape units to the views, then hold them: the mesh's 68 "
            "points nearer a real face's, for --landmarks (false: the placement's; docs/placement.md).");
DEFINE_int32(min_face_px, 48, "Smallest face the detector looks for, pixels.");
DEFINE_int32(redetect_full_search_every, 15,
             "After a head loss, search the whole frame at every face size on every N-th failed try and the one after "
             "it (the faces below --redetect_split_face_px, then the larger ones; a face found there has its eyes "
             "searched on the next try), and around the last face at about its size on the others (1: every size, "
             "in halves, on each try, for a face that comes back at another size; docs/performance.md).");
DEFINE_double(redetect_split_face_px, 80.0, "Where the every-size search splits its two tries, face width in pixels.");
DEFINE_int32(redetect_full_eye_face_px, 160,
             "A re-detection's thorough eye search (every second try): its first eye cascade on the face reduced to "
             "this width, pixels (0: full resolution); the further cascades stay at the quick tries' 120 px.");
DEFINE_double(eyebrow_rim_coverage, 0.6,
              "A glasses rim below a brow is found where a thin dark line crosses this share of the rectified brow, "
              "and painted out before the brow is matched (0: never; docs/feature_tracking.md, \"Glasses\").");
DEFINE_int32(eyebrow_rim_clearance_px, 5,
             "Where a glasses rim is found below a brow, the brow's templates are cut at least this many rectified "
             "rows above it (0: where the brow's parts are; 0..15 for the 30 px brow).");
DEFINE_double(eyebrow_outer_inset, 0.15,
              "The outer eyebrow part's centre this share of the way from the brow's outer vertex to its middle "
              "(0..0.5; 0 is the thesis's corner).");
DEFINE_double(eyebrow_neutral_recheck, 0.5,
              "An eyebrow unit near its bound has the brow fitted again from neutral; a part whose error there is "
              "under this share of its error takes that fit (0..1; 0: never).");
DEFINE_int32(mouth_lip_gap_px, 4, "Rectified pixels between the lip line and each lip template (--mouth).");
DEFINE_double(shutter, 0.5,
              "The exposure as a share of the frame interval: the mouth's and the eyebrows' templates and the frame "
              "are each blurred by the other's motion blur before they are matched. 0: no compensation. 0..1.");
DEFINE_bool(mouth_follow_light, true,
            "Scale the mouth's templates by the light's gain on the face about the mouth since the templates were "
            "cut, so that a change of light moves no lip (--mouth).");
DEFINE_bool(mouth_recheck_corners, true,
            "Search the mouth's corners again each frame with the stretcher and the depressor at 0, and keep the "
            "better match (--mouth).");
DEFINE_int32(mouth_harris_px, 4,
             "The mouth corners' templates centred on the strongest Harris corner within this many rectified "
             "pixels of the model's corners (algorithm 1, step 2; 0: on the model's corners) (--mouth).");
DEFINE_bool(mouth_landmark_corners, true,
            "Centre the mouth corners' templates on the placement's landmarks (dlib's mouth corners) instead of "
            "on --mouth_harris_px's Harris corners, where the placement has them (--mouth).");
DEFINE_double(mouth_hold_ratio, 6.0,
              "A mouth part matching worse than this many times its recent median is taken for hidden and holds its "
              "units (--mouth; 0: never).");
DEFINE_double(mouth_cover_ratio, 10.0,
              "The mouth taken for covered, all four units held, while the head template's points about it match "
              "this many times worse (relative to the face's) than their recent median (--mouth; 0: never; "
              "docs/feature_tracking.md).");
DEFINE_string(camera_model, "pinhole",
              "How the video was filmed: pinhole (a real lens; intrinsics from --fx --fy --cx --cy, else from the "
              "frame size) or weak (the thesis's weak perspective, for its ablation tables). docs/camera.md.");
DEFINE_double(fx, 0.0, "Pinhole focal length along x, pixels (0: --focal_prior times the frame width).");
DEFINE_double(fy, 0.0, "Pinhole focal length along y, pixels (0: as fx).");
DEFINE_double(cx, -1.0, "Pinhole principal point x, pixels (< 0: the frame's centre).");
DEFINE_double(cy, -1.0, "Pinhole principal point y, pixels (< 0: the frame's centre).");
DEFINE_double(focal_px, 0.0, "Sets both --fx and --fy, pixels (0: not used).");
DEFINE_string(calibration, "",
              "An OpenCV calibration file (YAML or XML, as cv::FileStorage writes it) whose camera_matrix (or K) "
              "gives fx, fy, cx, cy, for frames of the size it was calibrated at; its lens distortion is not "
              "modelled (docs/camera.md).");
DEFINE_double(focal_prior, 1.0,
              "The pinhole's focal length when none is given, in frame widths (1: a 53 degree horizontal field of "
              "view; docs/camera.md).");
DEFINE_bool(estimate_focal, true,
            "Without --fx: search for the focal length that best explains the video once the face has turned "
            "--focal_min_turn degrees out of the picture's plane, and use it when it is trusted (docs/camera.md). "
            "false: keep --focal_prior.");
DEFINE_double(focal_min_turn, 20.0,
              "With --estimate_focal: the turn out of the picture's plane (the largest angle between two key "
              "frames' face directions, degrees) from which the focal length is searched (docs/camera.md). > 0.");
DEFINE_int32(focal_placement_rounds, 2,
             "With a trusted focal estimate: rounds of the landmark placement's scale, position and roll searched "
             "so that its template matches the turned key frames best, each followed by the focal length searched "
             "again (docs/camera.md, \"The placement refined\"). 0: the placement is not refined. 0..10.");

namespace facetrack {

namespace {

// fx, fy, cx, cy from an OpenCV calibration file's camera_matrix (or K).
bool ReadCalibration(const std::string& path, CameraOptions* camera, std::string* error) {
  if (!std::filesystem::is_regular_file(path)) {
    *error = "--calibration=" + path + ": no such file";
    return false;
  }
  cv::FileStorage file;
  try {
    file.open(path, cv::FileStorage::READ);
  } catch (const cv::Exception& e) {
    *error = "--calibration=" + path + ": not a calibration file OpenCV can read (" + e.err + ")";
    return false;
  }
  if (!file.isOpened()) {
    *error = "--calibration=" + path + ": cannot open the calibration file";
    return false;
  }
  cv::Mat k;
  file["camera_matrix"] >> k;
  if (k.empty()) file["K"] >> k;
  if (k.rows != 3 || k.cols != 3) {
    *error = "--calibration=" + path + ": no 3x3 camera_matrix (or K) in it";
    return false;
  }
  k.convertTo(k, CV_64F);
  camera->fx = k.at<double>(0, 0);
  camera->fy = k.at<double>(1, 1);
  camera->cx = k.at<double>(0, 2);
  camera->cy = k.at<double>(1, 2);
  cv::Mat distortion;
  file["distortion_coefficients"] >> distortion;
  if (!distortion.empty() && cv::countNonZero(distortion != 0.0) > 0) {
    std::fprintf(stderr, "%s: its lens distortion is not modelled; the pinhole uses its camera matrix only\n",
                 path.c_str());
  }
  return true;
}

bool CameraOptionsFromFlags(CameraOptions* camera, std::string* error) {
  if (FLAGS_camera_model == "pinhole") {
    camera->model = Camera::Model::kPinhole;
  } else if (FLAGS_camera_model == "weak") {
    camera->model = Camera::Model::kWeakPerspective;
  } else {
    *error = "--camera_model=" + FLAGS_camera_model + ": use pinhole or weak";
    return false;
  }
  const bool given = FLAGS_fx != 0.0 || FLAGS_fy != 0.0 || FLAGS_focal_px != 0.0;
  if (FLAGS_focal_px != 0.0 && (FLAGS_fx != 0.0 || FLAGS_fy != 0.0)) {
    *error = "--focal_px sets both --fx and --fy: give it or them, not both";
    return false;
  }
  if (given && camera->model == Camera::Model::kWeakPerspective) {
    *error = "--fx, --fy and --focal_px describe a pinhole: they cannot go with --camera_model=weak";
    return false;
  }
  camera->fx = FLAGS_focal_px != 0.0 ? FLAGS_focal_px : FLAGS_fx;
  camera->fy = FLAGS_focal_px != 0.0 ? FLAGS_focal_px : FLAGS_fy;
  camera->cx = FLAGS_cx;
  camera->cy = FLAGS_cy;
  camera->focal_prior = FLAGS_focal_prior;
  if (!FLAGS_calibration.empty()) {
    if (given || FLAGS_cx >= 0.0 || FLAGS_cy >= 0.0 || camera->model == Camera::Model::kWeakPerspective) {
      *error = "--calibration gives the pinhole's intrinsics: leave out --fx, --fy, --cx, --cy, --focal_px and "
               "--camera_model=weak";
      return false;
    }
    if (!ReadCalibration(FLAGS_calibration, camera, error)) return false;
  }
  return camera->Check(error);
}


bool RobustLossFromName(const std::string& flag, const std::string& name, RobustLoss::Kind* kind,
                        std::string* error) {
  if (name == "cauchy") {
    *kind = RobustLoss::Kind::kCauchy;
  } else if (name == "geman_mcclure") {
    *kind = RobustLoss::Kind::kGemanMcClure;
  } else if (name == "none") {
    *kind = RobustLoss::Kind::kNone;
  } else {
    *error = flag + "=" + name + ": use cauchy, geman_mcclure or none";
    return false;
  }
  return true;
}

}  // namespace

bool PipelineOptionsFromFlags(PipelineOptions* options, std::string* error) {
  options->use_optical_flow = FLAGS_optical_flow;
  options->use_template = FLAGS_template_refinement;
  options->use_eyebrows = FLAGS_eyebrows;
  options->use_mouth = FLAGS_mouth;
  options->expression_point_weight = FLAGS_expression_point_weight;
  options->flow.remove_outliers = FLAGS_flow_outliers;
  options->templ.remove_outliers = FLAGS_template_outliers;
  options->templ.face_mads = FLAGS_template_face_mads;
  options->templ.normalization_mads = FLAGS_template_normalization_mads;
  if (FLAGS_flow_residual == "summed") {
    options->flow.residual = RegistrationResidual::kSummedDistance;
  } else if (FLAGS_flow_residual == "per_point") {
    options->flow.residual = RegistrationResidual::kPerPoint;
  } else {
    *error = "--flow_residual=" + FLAGS_flow_residual + ": use per_point or summed";
    return false;
  }
  if (!RobustLossFromName("--flow_loss", FLAGS_flow_loss, &options->flow.loss.kind, error)) return false;
  options->flow.loss.scale = FLAGS_flow_loss_px;
  if (!RobustLossFromName("--template_loss", FLAGS_template_loss, &options->templ.loss, error)) return false;
  options->templ.loss_contrast = FLAGS_template_loss_contrast;
  if (FLAGS_template_normalization == "start") {
    options->templ.normalization = TemplateTrackerOptions::Normalization::kStartPose;
  } else if (FLAGS_template_normalization == "previous") {
    options->templ.normalization = TemplateTrackerOptions::Normalization::kPreviousFrame;
  } else {
    *error = "--template_normalization=" + FLAGS_template_normalization + ": use start or previous";
    return false;
  }
  options->templ.grid.grid_step_px = FLAGS_grid_step_px;
  options->templ.grid.min_grid_step = FLAGS_min_grid_step;
  options->working_face_px = FLAGS_working_face_px;
  options->max_detection_width_px = FLAGS_max_detection_width_px;
  options->flow.window_px = FLAGS_flow_window_px;
  options->flow.pyramid_levels = FLAGS_flow_levels;
  options->flow.solve.max_iterations = FLAGS_flow_iterations;
  options->templ.solve.max_iterations = FLAGS_template_iterations;
  options->templ.solve.function_tolerance = FLAGS_template_tolerance;
  options->max_template_error = FLAGS_max_template_error;
  options->occluded_agreement_px = FLAGS_occluded_agreement_px;
  options->reproject_motion_px = FLAGS_reproject_motion_px;
  options->reproject_sigma_px2 = FLAGS_reproject_sigma_px2;
  options->templ.outlier_sigma = FLAGS_outlier_sigma;
  options->flow.outlier_c = FLAGS_flow_outlier_c;
  if (FLAGS_init == "landmarks") {
    options->init.use_landmarks = true;
  } else if (FLAGS_init == "viola_jones") {
    options->init.use_landmarks = false;
  } else if (FLAGS_init != "default") {
    *error = "--init=" + FLAGS_init + ": use landmarks, viola_jones or default";
    return false;
  }
  options->init.landmark_model = FLAGS_landmark_model;
  if (!FLAGS_placement_turn) options->init.turned_gain_full = 0.0;
  options->init.confirm_score = FLAGS_confirm_score;
  options->reacquire_tilt_frames = FLAGS_reacquire_tilt_frames;
  options->drift_check_every = FLAGS_drift_check_every;
  options->max_drift_eye_distances = FLAGS_drift_threshold;
  options->views.views = FLAGS_placement_views;
  options->views.every = FLAGS_placement_every;
  options->views.fit_shape = FLAGS_identity;
  options->init.min_face_px = FLAGS_min_face_px;
  options->init.redetect_full_search_every = FLAGS_redetect_full_search_every;
  options->init.redetect_split_face_px = FLAGS_redetect_split_face_px;
  options->init.redetect_full_eye_face_px = FLAGS_redetect_full_eye_face_px;
  options->eyebrows.outer_inset = FLAGS_eyebrow_outer_inset;
  options->eyebrows.rim_coverage = FLAGS_eyebrow_rim_coverage;
  options->eyebrows.rim_clearance_px = FLAGS_eyebrow_rim_clearance_px;
  options->eyebrows.neutral_recheck = FLAGS_eyebrow_neutral_recheck;
  options->mouth.lip_template_gap_px = FLAGS_mouth_lip_gap_px;
  options->mouth.hold_ratio = FLAGS_mouth_hold_ratio;
  options->mouth.cover_ratio = FLAGS_mouth_cover_ratio;
  options->shutter = FLAGS_shutter;
  options->mouth.follow_light = FLAGS_mouth_follow_light;
  options->mouth.harris_window_px = FLAGS_mouth_harris_px;
  options->mouth.landmark_corners = FLAGS_mouth_landmark_corners;
  options->mouth.recheck_neutral_corners = FLAGS_mouth_recheck_corners;
  if (!CameraOptionsFromFlags(&options->camera, error)) return false;
  options->estimate_focal = FLAGS_estimate_focal;
  options->focal.placement_rounds = FLAGS_focal_placement_rounds;
  options->focal.min_spread_deg = FLAGS_focal_min_turn;
  return options->Check(error);
}

std::vector<std::string> TrackedUnitsFromFlags() {
  std::vector<std::string> names;
  for (const std::string& name : TrackedAnimationUnits()) {
    const bool eyebrow = name.find("eyebrow") != std::string::npos;
    if (eyebrow ? FLAGS_eyebrows : FLAGS_mouth) names.push_back(name);
  }
  return names;
}

}  // namespace facetrack
