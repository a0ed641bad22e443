#pragma once

#include <string>

#include <opencv2/core.hpp>

namespace facetrack {

// The frames the Pipeline takes: 8-bit or 16-bit, grey, BGR or BGRA.
// Why a frame is not one of them; empty when it is.
std::string FrameProblem(const cv::Mat& frame);

// Such a frame as 8-bit grey (16-bit scaled by 1/257, colour by OpenCV's
// BGR-to-grey weights): the frame itself when it is 8-bit grey already,
// else converted into *buffer (reused when it has the size). A caller that
// converts its frames elsewhere (FrameSource, on its decoding thread) and
// gives the Pipeline the grey frame gets the same results.
cv::Mat ToGray8(const cv::Mat& frame, cv::Mat* buffer);

}  // namespace facetrack
