#pragma once

#include <functional>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include <facetrack/core/camera.h>
#include <facetrack/core/pose.h>
#include <facetrack/trackers/head_template.h>
#include <facetrack/trackers/template_tracker.h>

namespace facetrack {

// The focal length from the video itself (docs/camera.md): key frames of
// the tracked head (each its smoothed frame, pose and shape) and a search
// over the focal length for the camera under which the placement's template
// best matches them all. For each focal length tried the template is cut
// from the placement's frame through that camera and each key frame's pose
// is fitted to it (RefinePose, the template tracker's TemplateCost); the
// template's ZSSD-N (eq. 26) summed over the key frames is the search's
// cost. A head that turns shows the depth of the face in the perspective of
// each view, and under a wrong focal length no pose matches every view.
struct FocalEstimatorOptions {
  int max_key_frames = 12;          // Key frames kept; later frames are not taken. 4..100.
  // A frame becomes a key frame when the face has turned at least this far
  // from every key frame's direction (out of the picture's plane: a roll
  // about the line of sight shows no depth), degrees. > 0.
  double key_frame_turn_deg = 4.0;
  int min_key_frames = 6;  // The estimate is tried from this many key frames on. 4..max_key_frames.
  // ... and once their directions span this much (the largest angle between
  // two of them), degrees: a head turned 10 degrees each way. 0 < it <= 180.
  double min_spread_deg = 20.0;
  // The estimate is trusted, and used, when the estimates of the even and
  // the odd key frames alone (3 to 6 each) differ by at most this share,
  // and neither is at the searched range's end (docs/camera.md, step 4).
  // > 0.
  double max_disagreement = 0.10;
  // ... and when the key frames match the template at that focal length
  // with a mean ZSSD-N (eq. 26) of at most this (0.025: a correlation of
  // about 0.99). Worse, the model does not explain the views (a face the
  // placement fitted poorly, a turned start, an expression, glasses), and a
  // perspective read through it was 16 to 60 % off on the faces the set
  // does not have; on the set's faces the trusted estimates match at 0.001
  // to 0.021, the wrong ones at 0.029 or more (docs/camera.md, "The focal
  // length from the video"). > 0.
  double max_template_error = 0.025;
  // The focal lengths searched, in frame widths: 0.3 is a 118 degree lens,
  // 4 a 14 degree one. 0 < min < max.
  double min_widths = 0.3, max_widths = 4.0;
  // The search's steps: focal lengths this factor apart over the whole
  // range, then fine_step apart within a coarse step of the best. > 1.
  double coarse_step = 1.25, fine_step = 1.05;
  int max_iterations = 30;  // Of each key frame's pose fit. >= 1.
  // A template point is left out of a key frame's fits where its surface
  // faces the camera at less than this cosine (0.3: 72.5 degrees from its
  // normal; the parts the turn hides or shows at a grazing angle). 0..0.99.
  double min_facing_cos = 0.3;
  // The landmark placement refined with a trusted estimate (RefinePlacement):
  // this many rounds of its scale, position and roll searched at the focal
  // length, then the focal length searched again at the placement. The
  // predictor's points put a face's model a few percent small or a degree
  // rolled, and the template, cut there, carries that into every frame and
  // into the focal length (docs/camera.md, "The placement refined"). 0: not
  // refined. 0..10.
  int placement_rounds = 2;
  // The placement search's first steps, each halved placement_halvings
  // times: a share of the scale, pixels of position, degrees of roll. > 0.
  double placement_scale_step = 0.02, placement_shift_px = 2.0, placement_roll_deg = 1.0;
  // The tilt's first step (rx and ry), degrees, where RefinePlacement is
  // asked to search it. > 0.
  double placement_tilt_deg = 2.0;
  int placement_halvings = 4;  // >= 0.
  bool Check(std::string* error) const;
};

// One key frame: the head's pose then and the smoothed frame (CV_32FC1, as
// the template tracker reads it).
struct FocalKeyFrame {
  Pose pose;
  cv::Mat smooth;
};

// What a placement's refinement gave (RefinePlacement, RefinePlacementAndFocal).
struct PlacementRefinement {
  bool refined = false;  // The placement moved (its template matches the key frames better).
  Pose placement;        // The refined placement (the one given where not refined).
  // How it moved: a share of the scale, pixels, radians (the tilt, drx and
  // dry, where it was searched).
  double scale_change = 0.0, dx = 0.0, dy = 0.0, droll = 0.0, drx = 0.0, dry = 0.0;
  double before = 0.0;  // The key frames' mean ZSSD-N (eq. 26) at the placement given,
  double after = 0.0;   // and at the refined one.
  int evaluations = 0;  // Placements tried.
  double time_ms = 0.0;
  std::string Describe() const;  // For the log: "placement refined: ..." (or not).
};

// What an estimate gave.
struct FocalEstimate {
  bool solved = false;          // Searched (enough key frames and spread).
  bool trusted = false;         // solved, the halves agree, the template matches, nothing at the range's end.
  double fx = 0.0;              // The focal length, pixels (fy at the camera's aspect).
  double halves_fx[2] = {0.0, 0.0};  // The even and the odd key frames' estimates.
  double disagreement = 0.0;         // |ln(halves_fx[0] / halves_fx[1])|.
  double spread_deg = 0.0;           // The largest angle between two key frames' face directions.
  int key_frames = 0;
  double zssd = 0.0;        // The template's mean ZSSD-N over the key frames at fx.
  int evaluations = 0;      // Focal lengths tried.
  std::vector<Pose> poses;  // Each key frame's pose fitted at fx.
  // The placement refined with it (RefinePlacementAndFocal; not refined
  // where that was not asked for or did not improve it).
  PlacementRefinement placement;
  double time_ms = 0.0;
  std::string Describe() const; // One line for the log.
};

// The largest angle between two key frames' face directions, degrees.
double RotationSpreadDeg(const std::vector<FocalKeyFrame>& key_frames);

// Whether the key frames have turned enough to be searched: min_key_frames
// of them, their directions spanning min_spread_deg.
bool EnoughTurn(const std::vector<FocalKeyFrame>& key_frames, const FocalEstimatorOptions& options);

// Whether a tracked frame at `pose` is to be a key frame: room left, and its
// face direction key_frame_turn_deg or more from every key frame's.
bool WantsKeyFrame(const std::vector<FocalKeyFrame>& key_frames, const Pose& pose,
                   const FocalEstimatorOptions& options);

// The placement's template cut through `camera` on `shape` (the
// Pipeline's), without the points the ten units move, tracked or not: the
// search must not see an expression's change, nor the expression the
// trackers fit under the wrong camera, as perspective.
using TemplateThrough = std::function<HeadTemplate(const Camera& camera)>;

// The estimate over `key_frames`, for frames `width` wide: `shape` is the
// neutral shape the template is on; `camera` a pinhole whose principal point
// and aspect are kept; `templ` the template tracker's options (its depth gain
// is left out of the search's fits). Not solved (nothing set but spread_deg
// and key_frames) below min_key_frames or min_spread_deg.
FocalEstimate EstimateFocalLength(const std::vector<FocalKeyFrame>& key_frames, const TemplateThrough& cut,
                                  const Eigen::Matrix3Xd& shape, const std::vector<Eigen::Vector3i>& triangles,
                                  const Camera& camera, int width, const TemplateTrackerOptions& templ,
                                  const FocalEstimatorOptions& options);

// The key frames as they would have been tracked from placement `to`
// instead of `from` (each pose's TrackedFrom, core/pose.h).
std::vector<FocalKeyFrame> KeyFramesFrom(const std::vector<FocalKeyFrame>& key_frames, const Pose& from,
                                         const Pose& to);

// The placement's template cut through `camera` at `placement` (a pose in
// the placement's frame), as TemplateThrough cuts it at the placement's own.
using TemplateAt = std::function<HeadTemplate(const Camera& camera, const Pose& placement)>;

// The placement's in-plane pose (scale, tx, ty, rz; its tilt kept, or
// with search_tilt searched as well, rx and ry) under which the template
// cut at it best matches the key frames through `camera` (each key frame's
// pose fitted to it as EstimateFocalLength fits them, from its tracked
// pose, or with search_tilt from that pose turned with the placement,
// KeyFramesFrom): a search coordinate by coordinate, a step each way and
// again that way while it improves (up to five), the steps of
// FocalEstimatorOptions halved placement_halvings times. Where the head
// turns out of the picture's plane, a template cut at a misplaced model
// has its texture on the wrong depths, and no pose matches every view.
PlacementRefinement RefinePlacement(const std::vector<FocalKeyFrame>& key_frames, const TemplateAt& cut,
                                    const Eigen::Matrix3Xd& shape, const std::vector<Eigen::Vector3i>& triangles,
                                    const Camera& camera, const Pose& placement, const TemplateTrackerOptions& templ,
                                    const FocalEstimatorOptions& options, bool search_tilt = false);

// A trusted `estimate` (EstimateFocalLength at *placement) and its
// placement refined together: placement_rounds rounds of RefinePlacement at
// the estimate's focal length, each followed by EstimateFocalLength at the
// placement it gave, while that stays trusted and the placement improves.
// Returns the last trusted estimate (its `placement` refined where the
// placement moved) and leaves its placement in *placement. With
// search_tilt (a placement whose tilt the landmarks read: a turned face)
// the placement's tilt is searched too, and an estimate the template does
// not explain (solved, its template error above max_template_error) is
// refined as well: a first round at `camera`'s focal length, then the
// rounds as above; where none is trusted, `estimate` is returned and
// *placement left as it was.
FocalEstimate RefinePlacementAndFocal(const FocalEstimate& estimate, const std::vector<FocalKeyFrame>& key_frames,
                                      const TemplateAt& cut, const Eigen::Matrix3Xd& shape,
                                      const std::vector<Eigen::Vector3i>& triangles, const Camera& camera, int width,
                                      const TemplateTrackerOptions& templ, const FocalEstimatorOptions& options,
                                      Pose* placement, bool search_tilt = false);

}  // namespace facetrack
