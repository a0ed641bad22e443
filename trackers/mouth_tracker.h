#pragma once

#include <deque>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include <facetrack/core/camera.h>
#include <facetrack/core/candide_model.h>
#include <facetrack/core/pose.h>
#include <facetrack/trackers/head_template.h>
#include <facetrack/trackers/rectified_image.h>

namespace facetrack {

struct MouthTrackerOptions {
  int width_px = 100;           // Rectified mouth image, thesis table 1: 100 x 60. >= 40.
  int height_px = 60;           // >= 24.
  int lip_template_w_px = 30;   // Lip templates, rectified pixels. >= 6.
  int lip_template_h_px = 12;   // >= 4.
  // Rectified pixels between the lip line and each lip template (0: the
  // templates border it). >= 0, and gap + lip_template_h_px <= height_px / 2.
  int lip_template_gap_px = 4;
  int corner_template_px = 12;  // Corner templates (square). >= 5.
  int lip_search_px = 14;       // Vertical search of the lower lip (the jaw), +- rectified pixels. >= 1.
  int upper_lip_search_px = 6;  // Vertical search of the upper lip, which moves less, +- rectified pixels. >= 1.
  int corner_search_px = 8;     // Search of the corners, +- rectified pixels on both axes. >= 1.
  int harris_window_px = 4;     // Harris refinement of the corners at initialisation, +- rectified pixels. >= 0.
  // Not in the thesis: where the placement's landmark detector found the
  // mouth's corners (iBUG points 48 and 54), the corner templates are
  // centred there instead of on the Harris corner near the model's: the
  // model's corner lies off the lip corner by the placement's error, and
  // the strongest Harris response near it need not be the lip corner
  // (docs/decisions.md). A landmark further than corner_search_px from the
  // model's corner on either axis is not taken.
  bool landmark_corners = true;
  double max_yaw_rad = 0.349;   // 4.3.2: beyond +-20 deg the hidden corner copies the visible one. > 0.
  int iterations = 2;           // Match-and-update rounds per frame (the thesis: 1). >= 1.
  // Each frame, search both lips again from the closed mouth and keep the
  // better match of each (TrackMouth): a lip estimated too far open can
  // otherwise not come back.
  bool recheck_closed = true;
  // The same for the corners: searched again with the stretcher and the
  // depressor at 0, and the better match kept (TrackMouth).
  bool recheck_neutral_corners = true;
  // A part whose best match (ZSSD-N, eq. 42) is worse than hold_ratio times
  // its median over the last hold_history frames, and than hold_floor, is
  // not seen (an occluder) and does not move its units (MouthMatchHistory;
  // not in the thesis). hold_ratio 0: never. >= 0; hold_floor >= 0;
  // hold_history >= 1.
  double hold_ratio = 6.0;
  double hold_floor = 0.3;
  int hold_history = 50;
  // The mouth taken for covered, all four units held (not in the thesis):
  // when eq. 26 over the head template's points about the mouth
  // (MouthSurround, surround_margin), over eq. 26 of the frame (at least
  // cover_error_floor), exceeds cover_floor and cover_ratio times its median
  // over the last cover_history frames (MouthMatchHistory). An occluder that
  // comes from the side covers those points before the lips. cover_ratio 0:
  // never. Where the cover starts, the units go back to where they were
  // cover_lookback frames before: an occluder can reach the lips a few
  // frames before the ratio rises far enough (docs/decisions.md). No cover
  // is judged in the first cover_warmup frames of the history. cover_ratio,
  // cover_floor, surround_margin >= 0; cover_error_floor > 0; cover_history
  // >= 1; cover_lookback >= 1; cover_warmup in [1, cover_history].
  double cover_ratio = 10.0;
  double cover_floor = 0.5;
  double surround_margin = 0.5;
  double cover_error_floor = 0.02;
  int cover_history = 150;
  int cover_lookback = 4;
  int cover_warmup = 25;
  // The light (not in the thesis): eq. 42's numerator compares the
  // template's and the window's deviations from their means, so its best
  // window moves when the light's gain changes (a dimmer frame favours
  // windows of more contrast). With follow_light the templates' zero-mean
  // part is scaled by the light's gain about the mouth (TrackMouth's
  // `gain`), which leaves the best window where it was.
  bool follow_light = true;
  // Ranges the units are clamped to (algorithm 1, step d), CANDIDE units.
  double upper_lip_raiser_min = -0.5, upper_lip_raiser_max = 1.0;
  double jaw_drop_min = -0.2, jaw_drop_max = 1.2;
  double lip_stretcher_min = -1.0, lip_stretcher_max = 1.0;
  double lip_corner_depressor_min = -1.0, lip_corner_depressor_max = 1.0;
  bool Check(std::string* error) const;
};

// The mouth of one track (thesis section 4.3.2, algorithm 1, steps 1 to 3):
// its rectified region and the four part templates with their original
// locations o. Made at initialisation, kept by the Pipeline.
struct MouthModel {
  enum Part { kUpperLip = 0, kLowerLip = 1, kLeftCorner = 2, kRightCorner = 3, kNumParts = 4 };
  RectifiedRegion region;
  cv::Mat initial;                     // The rectified image at initialisation (CV_32FC1), the templates' source.
  cv::Mat templates[kNumParts];        // CV_32FC1 patches of `initial`.
  Eigen::Vector2d origins[kNumParts];  // o: the parts' centres in the rectified image, pixels.
  // The four units and how fast each moves its part (model units per unit):
  // upper lip raiser (vertex 87, y), jaw drop (vertex 40, y), lip stretcher
  // (corners 31 and 64, x) and lip corner depressor (corners, y). eq. 44's s_i.
  int au_upper = -1, au_jaw = -1, au_stretch = -1, au_depress = -1;
  double rate_upper = 0, rate_jaw = 0, rate_stretch_left = 0, rate_stretch_right = 0, rate_depress = 0;
  // The blur of the frame of initialisation (MouthBlur), rectified pixels:
  // known once the next frame's pose is, which gives the motion; none
  // before (TrackMouth then takes none).
  std::optional<Eigen::Vector2d> initial_blur;
  bool valid = false;
};

// Algorithm 1, steps 1 to 3, on the frame of initialisation (CV_32FC1) with
// the model at its identity shape (no animation). `landmarks`: the 68 iBUG
// points the placement found in that frame (its pixels), or none.
MouthModel MakeMouthModel(const CandideModel& model, const Eigen::Matrix3Xd& shape, const cv::Mat& image,
                          const Pose& pose, const Camera& camera, const MouthTrackerOptions& options,
                          const std::vector<Eigen::Vector2d>& landmarks = {});

struct MouthResult {
  Eigen::Vector2d displacement[MouthModel::kNumParts];      // do - o of the last round, rectified pixels.
  double similarity[MouthModel::kNumParts] = {0, 0, 0, 0};  // eq. 42 at the best match.
  cv::Mat rectified;                                        // The last round's rectified image (for pictures).
};

// How well each part matched over the recent frames, frame-loop state kept
// by the Pipeline: a part that matches far worse than it has been matching
// is taken for hidden and holds its units (MouthTrackerOptions::hold_ratio).
// The median follows the footage: a webcam's blurred mouth matches at 0.2
// where a sharp one matches at 0.02.
class MouthMatchHistory {
 public:
  // The ZSSD-N above which a part is not seen in this frame (infinite before
  // the first frame is added, or with hold_ratio 0).
  double HoldAbove(int part) const { return hold_above_[part]; }
  // A frame's final matches; the thresholds for the next frame follow.
  void Add(const double similarity[MouthModel::kNumParts], const MouthTrackerOptions& options);
  // The same for the mouth's cover (MouthTrackerOptions::cover_ratio): the
  // ratio above which the next frame's mouth is covered.
  double CoverAbove() const { return cover_above_; }
  void AddCover(double cover, const MouthTrackerOptions& options);

 private:
  static constexpr double kNever = std::numeric_limits<double>::infinity();
  std::deque<double> recent_[MouthModel::kNumParts];
  double hold_above_[MouthModel::kNumParts] = {kNever, kNever, kNever, kNever};
  std::deque<double> recent_cover_;
  double cover_above_ = kNever;
  std::vector<double> sorted_;  // Reused for the medians.
};

// The head template's points about the mouth (not in the thesis): inside
// the mouth's rectified region widened by `margin` times its width and
// height on each side, in the frontal view of `shape`, on triangles that no
// vertex flagged in `moved` (one flag per vertex: those the mouth's units
// move) belongs to. Cheeks, chin and the skin under the nose: an expression
// leaves them matching the template, an occluder over the mouth covers
// them, and one that comes from the side covers them before the lips.
std::vector<int> MouthSurround(const MouthModel& mouth, const HeadTemplate& head, const Eigen::Matrix3Xd& shape,
                               const std::vector<Eigen::Vector3i>& triangles, const std::vector<bool>& moved,
                               double margin);

// The mouth's motion blur in a frame (RegionBlur at the mouth's centre,
// between the corners), rectified pixels. `shape` is the deformed model.
Eigen::Vector2d MouthBlur(const MouthModel& mouth, const Eigen::Matrix3Xd& shape, const Pose& from, const Pose& to,
                          const Camera& camera, double shutter);

// Algorithm 1, step 4, for one frame: the rectified image with the current
// animation (eq. 41), a similarity map per part (eq. 42, 43), the best
// matches, the y-rotation rule, and the units updated by eq. 44 and clamped.
// `animation` (alpha of eq. 5) is read and updated; `identity` is sigma.
// `blur` is the frame's (MouthBlur): where it or the initial frame's is
// half a pixel or more, the templates take the frame's blur and the frame
// the templates', so that both carry the same.
// With a `history`, a part whose final match it takes for hidden leaves its
// units as they were before the frame (the corners: the stretcher and the
// depressor, when a corner in view is hidden), and the frame's matches are
// added to it.
// `gain` is the light's about the mouth against the frame of
// initialisation's (the Pipeline's MatchOver of the head template's points
// about it): with options.follow_light the templates' zero-mean part is
// multiplied by it. > 0.
MouthResult TrackMouth(const MouthModel& mouth, const CandideModel& model, const Eigen::VectorXd& identity,
                       const cv::Mat& image, const Pose& pose, const Camera& camera, const Eigen::Vector2d& blur,
                       double gain, const MouthTrackerOptions& options, Eigen::VectorXd* animation,
                       MouthMatchHistory* history = nullptr);

// eq. 42, 43: the ZSSD-N of a template against the window of `image` whose
// top-left corner is (x, y), normalised over the whole search area `area`.
double MouthSimilarity(const cv::Mat& templ, const cv::Mat& image, int x, int y, double area_sum_sq, int area_count);

// The same for every top-left corner in `corners` (which must keep the
// window inside the image), at once: the template's correlation with the
// image and the windows' sums from integral images,
// since sum ((t - mean t) - (I - mean I))^2 = sum t'^2 - 2 sum t' I +
// sum I^2 - n (mean I)^2. CV_64FC1, corners.height x corners.width.
cv::Mat MouthSimilarityMap(const cv::Mat& templ, const cv::Mat& image, const cv::Rect& corners, double area_sum_sq,
                           int area_count);

}  // namespace facetrack
