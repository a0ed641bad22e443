#pragma once

#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include <facetrack/core/candide_model.h>
#include <facetrack/core/camera.h>
#include <facetrack/core/pose.h>
#include <facetrack/solvers/solve_options.h>
#include <facetrack/trackers/rectified_image.h>

namespace facetrack {

struct EyebrowTrackerOptions {
  int size_px = 30;            // Rectified eyebrow image, thesis table 1: 30 x 30. >= 16.
  int template_w_px = 7;       // Part templates, rectified pixels. >= 3.
  int template_h_px = 9;       // >= 3.
  double shape_weight = 4.0;   // eq. 46: c. >= 0.
  double max_step_px = 6.0;    // A part moves at most this far per frame (rectified pixels). > 0.
  double outer_inset = 0.15;   // The outer part's centre this share of the way to the middle part's. 0..0.5.
  double raise_min = -0.15;    // The eyebrow units are clamped to this range, model units. < raise_max.
  double raise_max = 0.15;
  // A unit near its bound: the brow fitted again from neutral, and a part whose
  // error there is under this share of its error at the estimate takes that
  // fit (TrackEyebrow; not in the thesis). 0: never. 0..1.
  double neutral_recheck = 0.5;
  // The turned head (not in the thesis; algorithm 1's yaw rule, step 4c,
  // for the brows): beyond this yaw the far brow's outer part lies on the
  // side of the head, foreshortened and near the silhouette, and its unit
  // keeps the value it had before the frame (TrackEyebrow). ry > 0 turns
  // the nose to the image right and the subject's left brow away.
  // 0.436: 25 degrees. > 0.
  double max_yaw_rad = 0.436;
  // Glasses (not in the thesis): a rim's top bar below the brow is a dark
  // line straight across the rectified brow, which the brow's templates
  // would follow. At initialisation a row darker than the rows rim_gap_px
  // above and below it by rim_contrast grey levels, in at least
  // rim_coverage of the columns, below the brow's corners, is taken for a
  // rim (up to 2 rim_gap_px - 1 rows thick); it is then found again in
  // every frame near where it was and painted out of the rectified image
  // (the templates' too) before the fit (docs/feature_tracking.md,
  // "Glasses"). rim_coverage 0: never. 0..1.
  double rim_coverage = 0.6;
  double rim_contrast = 10.0;  // > 0.
  int rim_gap_px = 2;          // 1..4.
  // A rim found keeps the parts' templates this many rows above its row:
  // a template whose lowest row would come closer is cut higher, and the
  // part's centre moves up with it. A brow just above a rim then matches by
  // its upper edge and the skin above, which move with it; the rim's corners
  // and sides, which the painting leaves and which do not move with the
  // brow, stay out of the templates (docs/feature_tracking.md, "Glasses").
  // 0: the templates where the parts are. 0..size_px / 2.
  int rim_clearance_px = 5;
  SolveOptions solve{10};
  bool Check(std::string* error) const;
};

// One eyebrow of a track (section 4.3.3): its rectified region, the three
// parts' initial centres and templates, their units and rates. Made at
// initialisation, kept by the Pipeline.
struct EyebrowModel {
  RectifiedRegion region;
  std::vector<Eigen::Vector2d> centres;  // Outer, middle, inner; rectified pixels.
  std::vector<cv::Mat> templates;        // CV_32FC1 patches of `initial`.
  cv::Mat initial;                       // The rectified brow at initialisation (rim painted out), CV_32FC1.
  int units[3] = {-1, -1, -1};           // raise_{l,r}_{o,m,i}_eyebrow.
  double rates[3] = {0, 0, 0};           // Their vertical motion per unit at the part's vertex, model units.
  // A glasses rim found below the brow at initialisation
  // (EyebrowTrackerOptions::rim_coverage): its row in the rectified image; -1: none.
  int rim_row = -1;
  bool left = true;  // The subject's left eyebrow (model x > 0).
  // The blur of the frame of initialisation (EyebrowBlur), rectified
  // pixels: known once the next frame's pose is; none before.
  std::optional<Eigen::Vector2d> initial_blur;
  bool valid = false;
};

// left: the subject's left eyebrow (model x > 0, vertices 15, 16, 17), else
// the right one (48, 49, 50). image: CV_32FC1; shape: the identity shape.
EyebrowModel MakeEyebrowModel(const CandideModel& model, const Eigen::Matrix3Xd& shape, bool left,
                              const cv::Mat& image, const Pose& pose, const Camera& camera,
                              const EyebrowTrackerOptions& options);

// eq. 41: the brow rectified with the model deformed to `identity` and
// `animation`, a rim found at initialisation painted out: what the fit
// matches the templates in. CV_32FC1, size_px a side.
cv::Mat RenderBrow(const EyebrowModel& brow, const CandideModel& model, const Eigen::VectorXd& identity,
                   const cv::Mat& image, const Pose& pose, const Camera& camera, const EyebrowTrackerOptions& options,
                   const Eigen::VectorXd& animation);

// The brow's motion blur in a frame (RegionBlur at its middle part's
// vertex), rectified pixels. `shape` is the deformed model.
Eigen::Vector2d EyebrowBlur(const EyebrowModel& brow, const Eigen::Matrix3Xd& shape, const Pose& from, const Pose& to,
                            const Camera& camera, double shutter);

struct EyebrowResult {
  double displacement_px[3] = {0, 0, 0};  // The fit's part offsets, rectified pixels (down positive).
  SolveSummary summary;
  cv::Mat rectified;
};

// One frame: the rectified eyebrow with the current animation (eq. 41), the
// fit of eq. 48 of one EyebrowCost (with ceres::TinySolver), and the units updated
// with the parts' displacements in model units (as eq. 44) and clamped; when a
// unit ends near its bound, a second fit from the neutral brow
// (EyebrowTrackerOptions::neutral_recheck). `blur` is the frame's
// (EyebrowBlur): where it or the initial frame's is half a pixel or more,
// the templates take the frame's blur and the rectified brow the
// templates', so that both carry the same (as TrackMouth's).
EyebrowResult TrackEyebrow(const EyebrowModel& brow, const CandideModel& model, const Eigen::VectorXd& identity,
                           const cv::Mat& image, const Pose& pose, const Camera& camera, const Eigen::Vector2d& blur,
                           const EyebrowTrackerOptions& options, Eigen::VectorXd* animation);

}  // namespace facetrack
