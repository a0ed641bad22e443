#pragma once

#include <condition_variable>
#include <deque>
#include <mutex>
#include <string>
#include <thread>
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
  FrameSource() = default;
  FrameSource(const FrameSource&) = delete;
  FrameSource& operator=(const FrameSource&) = delete;
  ~FrameSource();  // Stops the decoding thread, if any.

  bool Open(const InputSpec& input, std::string* error);
  // Decodes up to `depth` frames ahead on a thread of its own from now on,
  // so that decoding overlaps the caller's work on a second core; Read then
  // hands them out in the same order, with the same errors. Call once, after
  // Open.
  void StartDecodingAhead(int depth);
  // From now on Read also gives each frame in 8-bit grey (ToGray8,
  // trackers/grey_frame.h), converted where it is decoded: on the decoding
  // thread when decoding ahead. Call after Open, before StartDecodingAhead.
  void AlsoGrey() { grey_ = true; }
  // The next frame; false at the end, or with *error set when a frame cannot
  // be read (an image file that is not an image, a decoder's exception), and
  // false from then on.
  // *decode_ms, if given, is the time the frame's decoding took (on the
  // decoding thread when decoding ahead, not the time Read waited). The
  // frame *frame held before, if nothing else refers to it, is decoded into
  // again: pass the same cv::Mat each time to save an allocation per frame.
  // With AlsoGrey(), *grey (if given) gets the frame in grey, decoded into
  // again as *frame is; its conversion counts in *decode_ms.
  bool Read(cv::Mat* frame, std::string* error, double* decode_ms = nullptr, cv::Mat* grey = nullptr);

  const std::string& name() const { return name_; }
  double fps() const { return fps_; }
  int expected() const { return expected_; }  // Frames the input says it has; 0 when unknown.

 private:
  struct Decoded {
    cv::Mat frame;
    cv::Mat grey;  // With grey_: the frame in grey (its own buffer, or a header of frame when it is grey).
    bool ok = false;
    std::string error;
    double ms = 0.0;
  };
  Decoded Decode();  // The next frame, read on the caller's thread.
  void DecodeLoop();

  std::string name_;
  cv::VideoCapture capture_;
  std::vector<std::string> files_;
  bool images_ = false;
  size_t next_ = 0;
  double fps_ = 25.0;
  int expected_ = 0;
  int decoded_ = 0;  // Frames decoded so far, for the messages.

  // Decoding ahead: the thread fills `ahead_` (at most depth_ items) and
  // ends after the item that is not ok (the end or an error).
  std::thread thread_;
  std::mutex mutex_;
  std::condition_variable changed_;
  std::deque<Decoded> ahead_;
  std::vector<cv::Mat> spare_;       // Frames given back by Read's caller, to decode into,
  std::vector<cv::Mat> spare_grey_;  // and their grey buffers.
  bool grey_ = false;
  size_t depth_ = 0;
  bool stop_ = false;
  bool ended_ = false;  // Read has met the end or an error: it reads no further.
};

// True for the file names FrameSource reads as images in a folder.
bool IsImageFile(const std::string& path);
// True for the file names taken as videos from a folder of inputs.
bool IsVideoFile(const std::string& path);

}  // namespace facetrack
