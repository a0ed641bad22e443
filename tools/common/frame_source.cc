#include <facetrack/tools/common/frame_source.h>

#include <algorithm>
#include <chrono>
#include <filesystem>

#include <opencv2/imgcodecs.hpp>

#include <facetrack/trackers/grey_frame.h>

namespace facetrack {
namespace {

std::string LowerExtension(const std::string& path) {
  std::string ext = std::filesystem::path(path).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
  return ext;
}

}  // namespace

bool IsImageFile(const std::string& path) {
  static const char* const kExtensions[] = {".png", ".jpg", ".jpeg", ".ppm", ".pgm", ".bmp", ".tif", ".tiff"};
  const std::string ext = LowerExtension(path);
  return std::find(std::begin(kExtensions), std::end(kExtensions), ext) != std::end(kExtensions);
}

bool IsVideoFile(const std::string& path) {
  static const char* const kExtensions[] = {".avi", ".mp4", ".mov", ".mkv", ".m4v", ".mpg",
                                            ".mpeg", ".wmv", ".webm", ".flv", ".ogv", ".3gp"};
  const std::string ext = LowerExtension(path);
  return std::find(std::begin(kExtensions), std::end(kExtensions), ext) != std::end(kExtensions);
}

bool FrameSource::Open(const InputSpec& input, std::string* error) {
  name_ = input.Name();
  std::error_code ec;
  if (input.kind == InputSpec::Kind::kImages) {
    images_ = true;
    if (!std::filesystem::is_directory(input.path, ec)) {
      *error = input.path + ": not a folder";
      return false;
    }
    for (const auto& entry : std::filesystem::directory_iterator(input.path, ec)) {
      if (entry.is_regular_file(ec) && IsImageFile(entry.path().string())) files_.push_back(entry.path().string());
    }
    if (ec) {
      *error = input.path + ": cannot list the folder: " + ec.message();
      return false;
    }
    std::sort(files_.begin(), files_.end());
    if (files_.empty()) {
      *error = input.path + ": no images in the folder";
      return false;
    }
    expected_ = static_cast<int>(files_.size());
    return true;
  }
  if (input.kind == InputSpec::Kind::kVideo) {
    if (!std::filesystem::is_regular_file(input.path, ec)) {
      *error = input.path + (std::filesystem::exists(input.path, ec) ? ": not a file" : ": no such file");
      return false;
    }
    if (std::filesystem::file_size(input.path, ec) == 0) {
      *error = input.path + ": the file is empty";
      return false;
    }
    capture_.open(input.path);
  } else {
    capture_.open(input.camera);
  }
  if (!capture_.isOpened()) {
    *error = name_ + ": cannot open as a video (not a video, or a format OpenCV's FFmpeg cannot read)";
    return false;
  }
  fps_ = capture_.get(cv::CAP_PROP_FPS);
  if (!(fps_ > 0.0 && fps_ < 1000.0)) fps_ = 25.0;
  expected_ = input.kind == InputSpec::Kind::kCamera ? 0 : static_cast<int>(capture_.get(cv::CAP_PROP_FRAME_COUNT));
  if (expected_ < 0) expected_ = 0;
  return true;
}

FrameSource::~FrameSource() {
  if (thread_.joinable()) {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      stop_ = true;
    }
    changed_.notify_all();
    thread_.join();
  }
}

FrameSource::Decoded FrameSource::Decode() {
  const auto t0 = std::chrono::steady_clock::now();
  Decoded d;
  {
    // A frame the reader has given back: decoding into it allocates nothing.
    std::lock_guard<std::mutex> lock(mutex_);
    if (!spare_.empty()) {
      d.frame = std::move(spare_.back());
      spare_.pop_back();
    }
    if (!spare_grey_.empty()) {
      d.grey = std::move(spare_grey_.back());
      spare_grey_.pop_back();
    }
  }
  try {
    if (images_) {
      if (next_ < files_.size()) {
        const std::string& path = files_[next_++];
        d.frame = cv::imread(path, cv::IMREAD_UNCHANGED);
        d.ok = !d.frame.empty();
        if (!d.ok) d.error = path + ": cannot read the image";
      }
    } else {
      d.ok = capture_.read(d.frame) && !d.frame.empty();
    }
  } catch (const cv::Exception& e) {
    d.ok = false;
    d.error = name_ + ": cannot decode frame " + std::to_string(decoded_ + 1) + ": " + e.what();
  }
  if (d.ok) ++decoded_;
  if (d.ok && grey_) {
    const std::string problem = FrameProblem(d.frame);
    if (!problem.empty()) {
      d.ok = false;
      d.error = name_ + ": frame " + std::to_string(decoded_) + ": " + problem;
    } else {
      cv::Mat buffer = std::move(d.grey);
      d.grey = ToGray8(d.frame, &buffer);
    }
  }
  d.ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  return d;
}

void FrameSource::StartDecodingAhead(int depth) {
  if (thread_.joinable() || depth < 1) return;
  depth_ = static_cast<size_t>(depth);
  thread_ = std::thread([this] { DecodeLoop(); });
}

void FrameSource::DecodeLoop() {
  for (;;) {
    {
      std::unique_lock<std::mutex> lock(mutex_);
      changed_.wait(lock, [this] { return stop_ || ahead_.size() < depth_; });
      if (stop_) return;
    }
    Decoded d = Decode();  // Outside the lock: the reader takes frames meanwhile.
    const bool last = !d.ok;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      ahead_.push_back(std::move(d));
    }
    changed_.notify_all();
    if (last) return;
  }
}

bool FrameSource::Read(cv::Mat* frame, std::string* error, double* decode_ms, cv::Mat* grey) {
  if (ended_) return false;
  // The caller's last frame (and grey frame), held by nobody else: decoded into again.
  auto held_alone = [](const cv::Mat* m) {
    return m != nullptr && m->u != nullptr && m->u->refcount == 1 && m->u->origdata != nullptr;
  };
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (held_alone(frame) && spare_.size() < depth_ + 1) spare_.push_back(std::move(*frame));
    if (held_alone(grey) && spare_grey_.size() < depth_ + 1) {
      spare_grey_.push_back(std::move(*grey));
    }
  }
  *frame = cv::Mat();
  if (grey != nullptr) *grey = cv::Mat();
  Decoded d;
  if (thread_.joinable()) {
    std::unique_lock<std::mutex> lock(mutex_);
    changed_.wait(lock, [this] { return !ahead_.empty(); });
    d = std::move(ahead_.front());
    ahead_.pop_front();
    lock.unlock();
    changed_.notify_all();
  } else {
    d = Decode();
  }
  ended_ = !d.ok;
  if (decode_ms != nullptr) *decode_ms = d.ms;
  if (!d.error.empty()) *error = d.error;
  if (!d.ok) return false;
  *frame = std::move(d.frame);
  if (grey != nullptr) *grey = std::move(d.grey);
  return true;
}

}  // namespace facetrack
