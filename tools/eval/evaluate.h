#pragma once

#include <string>
#include <vector>

#include <facetrack/tools/common/csv.h>

namespace facetrack {

// The error measures of docs/conventions.md (thesis eq. 49, 50) for one
// sequence. Rotations in degrees, scale and translation in pixels.
struct SequenceErrors {
  std::string name;
  int frames = 0;       // Ground-truth frames.
  int lost_frames = 0;  // success = 0, missing, rotation error > 15 deg or translation error > face width / 4.
  int head_losses = 0;  // Runs of lost frames.
  // RMS (eq. 49) and MAE over the frames that are not lost, in the order
  // rx, ry, rz (deg), scale (px at the face edge: ds * 0.61), tx, ty (px).
  double rms[6] = {0, 0, 0, 0, 0, 0};
  double mae[6] = {0, 0, 0, 0, 0, 0};
  double e_rot() const { return rms[0] + rms[1] + rms[2]; }    // Tables 6 to 8.
  double e_trans() const { return rms[3] + rms[4] + rms[5]; }  // e_scale + e_xtrans + e_ytrans.
  // Per animation unit (TrackedAnimationUnits() order): RMS error and the
  // Pearson correlation with the truth; NaN where the truth or the tracked
  // series does not vary (correlation) or is absent.
  std::vector<double> au_rms;
  std::vector<double> au_correlation;
  std::vector<double> au_truth_range;  // max - min of the truth.
};

// Compares tracked rows with ground-truth rows, matched by frame number.
SequenceErrors Evaluate(const std::string& name, const std::vector<TrackingRow>& tracked,
                        const std::vector<TrackingRow>& truth);

// The mean over sequences (eq. 50) of each measure; counts are summed.
SequenceErrors MeanOver(const std::vector<SequenceErrors>& sequences);

// Boston University ground truth (<seq>.dat): the first row skipped, columns
// 5, 6, 7 (1-based) roll, pitch, yaw in degrees, one row per frame. Returned
// as rows with rx = pitch, ry = yaw, rz = roll (radians) times `signs`
// (pitch, yaw, roll), success = 1; scale and translation 0. Errors name the
// file and line.
bool ReadBostonGroundTruth(const std::string& path, const double signs[3], std::vector<TrackingRow>* rows,
                           std::string* error);

// The Boston protocol (section 5.1.1): a series' rotations minus their values
// in its first successful frame; scale and translation, which the Boston
// truth does not give, set to 0.
void ReferenceToFirstFrame(std::vector<TrackingRow>* rows);

// The tracked series shifted, every parameter, by its error in its first
// tracked frame, so that the placement error of the initialisation drops out
// and what remains is what tracking added (drift, noise, losses).
void AlignToTruthAtFirstFrame(const std::vector<TrackingRow>& truth, std::vector<TrackingRow>* tracked);

// Tables in the thesis's layout (tables 3 to 8): Markdown and CSV.
std::string PoseTableMarkdown(const std::vector<SequenceErrors>& sequences, bool mae);
std::string AnimationTableMarkdown(const std::vector<SequenceErrors>& sequences);
std::string ErrorsCsv(const std::vector<SequenceErrors>& sequences);
// Table 9: de = e(other) - e(this), per sequence; positive: this run is better.
std::string CompareTableMarkdown(const std::vector<SequenceErrors>& base, const std::vector<SequenceErrors>& other,
                                 const std::string& base_label, const std::string& other_label);

}  // namespace facetrack
