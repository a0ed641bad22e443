#include <facetrack/trackers/grey_frame.h>

#include <opencv2/imgproc.hpp>

namespace facetrack {

std::string FrameProblem(const cv::Mat& frame) {
  if (frame.empty()) return "the frame is empty";
  if (frame.depth() != CV_8U && frame.depth() != CV_16U) {
    return "the frame is not 8-bit or 16-bit (OpenCV depth " + std::to_string(frame.depth()) + ")";
  }
  if (frame.channels() != 1 && frame.channels() != 3 && frame.channels() != 4) {
    return "the frame has " + std::to_string(frame.channels()) + " channels, not 1, 3 or 4";
  }
  return "";
}

cv::Mat ToGray8(const cv::Mat& frame, cv::Mat* buffer) {
  cv::Mat eight = frame;
  if (frame.depth() == CV_16U) frame.convertTo(eight, CV_8U, 1.0 / 257.0);
  if (eight.channels() == 1) return eight;
  cv::cvtColor(eight, *buffer, eight.channels() == 3 ? cv::COLOR_BGR2GRAY : cv::COLOR_BGRA2GRAY);
  return *buffer;
}

}  // namespace facetrack
