#include "tools/common/frame_source.h"

#include <algorithm>
#include <filesystem>

#include <opencv2/imgcodecs.hpp>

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

bool FrameSource::Read(cv::Mat* frame, std::string* error) {
  if (images_) {
    if (next_ >= files_.size()) return false;
    const std::string& path = files_[next_++];
    *frame = cv::imread(path, cv::IMREAD_UNCHANGED);
    if (frame->empty()) {
      *error = path + ": cannot read the image";
      return false;
    }
    return true;
  }
  return capture_.read(*frame) && !frame->empty();
}

}  // namespace facetrack
