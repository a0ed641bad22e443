#pragma once

#include <string>
#include <vector>

#include <opencv2/core.hpp>
#include <opencv2/videoio.hpp>

namespace facetrack {

// One input of facetrack-track or facetrack-bench: a video file, a folder of
// images (a sequence, in name order) or a camera.
struct InputSpec {
  enum class Kind { kVideo, kImages, kCamera };
  Kind kind = Kind::kVideo;
  std::string path;  // The video or the folder.
  int camera = -1;   // kCamera: the index.
  std::string Name() const { return kind == Kind::kCamera ? "camera " + std::to_string(camera) : path; }
};

// Reads the frames of an InputSpec. Every error names the input.
class FrameSource {
 public:
  bool Open(const InputSpec& input, std::string* error);
  // The next frame; false at the end, or with *error set when a frame cannot
  // be read (an image file that is not an image).
  bool Read(cv::Mat* frame, std::string* error);

  const std::string& name() const { return name_; }
  double fps() const { return fps_; }
  int expected() const { return expected_; }  // Frames the input says it has; 0 when unknown.

 private:
  std::string name_;
  cv::VideoCapture capture_;
  std::vector<std::string> files_;
  bool images_ = false;
  size_t next_ = 0;
  double fps_ = 25.0;
  int expected_ = 0;
};

// True for the file names FrameSource reads as images in a folder.
bool IsImageFile(const std::string& path);
// True for the file names taken as videos from a folder of inputs.
bool IsVideoFile(const std::string& path);

}  // namespace facetrack
