#pragma once

#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include <facetrack/tools/common/csv.h>

namespace facetrack {

// A picture of a tracked sequence against its truth, as the thesis's figures
// 9, 11 and 13: one panel per pose parameter (rotations in degrees, scale and
// translation in pixels), the truth dashed grey, the tracker solid, frames the
// tracker reports lost shaded red.
cv::Mat PlotSequence(const std::string& title, const std::vector<TrackingRow>& tracked,
                     const std::vector<TrackingRow>& truth);

// Animation units over time (one panel, a line per unit, up to six
// colours; frames without a pose left blank) above a strip of a feature's
// rectified images at some frames, each marked on the time axis, so that a
// reader sees whether the movements were caught (issue 5): the mouth's or
// the eyebrows'. unit_names: the au_* columns of `rows`, in order; strip:
// (frame, CV_32FC1 image) pairs.
cv::Mat PlotUnits(const std::string& title, const std::vector<TrackingRow>& rows,
                       const std::vector<std::string>& unit_names, const std::vector<std::pair<int, cv::Mat>>& strip);

}  // namespace facetrack
