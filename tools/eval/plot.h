#pragma once

#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "tools/common/csv.h"

namespace facetrack {

// A picture of a tracked sequence against its truth, as the thesis's figures
// 9, 11 and 13: one panel per pose parameter (rotations in degrees, scale and
// translation in pixels), the truth dashed grey, the tracker solid, frames the
// tracker reports lost shaded red.
cv::Mat PlotSequence(const std::string& title, const std::vector<TrackingRow>& tracked,
                     const std::vector<TrackingRow>& truth);

}  // namespace facetrack
