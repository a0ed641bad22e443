#include <facetrack/test/catch.h>  // First: see the header.

#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include <facetrack/tools/common/frame_source.h>

namespace {

namespace fs = std::filesystem;

fs::path FreshDir(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() / ("facetrack_frame_source_" + name);
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

// Each frame a different picture: its number drawn large.
cv::Mat Numbered(int k) {
  cv::Mat frame(120, 160, CV_8UC3, cv::Scalar(20 * (k % 10), 90, 200));
  cv::putText(frame, std::to_string(k), cv::Point(20, 90), cv::FONT_HERSHEY_SIMPLEX, 2.5, cv::Scalar(255, 255, 255),
              4);
  return frame;
}

// A fresh 160x120 MJPG video of `frames` numbered frames, as an input.
facetrack::InputSpec NumberedVideo(const std::string& name, int frames) {
  facetrack::InputSpec input;
  input.path = (FreshDir(name) / "numbered.avi").string();
  cv::VideoWriter writer(input.path, cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), 25.0, cv::Size(160, 120));
  REQUIRE(writer.isOpened());
  for (int k = 0; k < frames; ++k) writer.write(Numbered(k));
  return input;
}

struct ReadAll {
  std::vector<cv::Mat> frames;
  std::string error;
};

ReadAll Read(const facetrack::InputSpec& input, int decode_ahead) {
  facetrack::FrameSource source;
  ReadAll all;
  REQUIRE(source.Open(input, &all.error));
  if (decode_ahead > 0) source.StartDecodingAhead(decode_ahead);
  cv::Mat frame;
  double ms = -1.0;
  while (source.Read(&frame, &all.error, &ms)) {
    CHECK(ms >= 0.0);
    all.frames.push_back(frame.clone());
  }
  // After the end, reading again still says the end, with the same error.
  const std::string error = all.error;
  CHECK_FALSE(source.Read(&frame, &all.error));
  CHECK(all.error == error);
  return all;
}

bool Same(const cv::Mat& a, const cv::Mat& b) {
  return a.size() == b.size() && a.type() == b.type() && cv::norm(a, b, cv::NORM_INF) == 0.0;
}

}  // namespace

TEST_CASE("Decoding ahead hands out a video's frames as reading them in turn does", "[tools][frames]") {
  const facetrack::InputSpec input = NumberedVideo("video", 30);
  const ReadAll direct = Read(input, 0);
  REQUIRE(direct.frames.size() == 30);
  CHECK(direct.error.empty());
  for (int depth : {1, 2, 5}) {
    INFO("depth " << depth);
    const ReadAll ahead = Read(input, depth);
    REQUIRE(ahead.frames.size() == direct.frames.size());
    CHECK(ahead.error.empty());
    for (size_t k = 0; k < direct.frames.size(); ++k) CHECK(Same(ahead.frames[k], direct.frames[k]));
  }
}

TEST_CASE("Decoding ahead stops at an unreadable image with the same message, in the same place", "[tools][frames]") {
  const fs::path dir = FreshDir("images");
  for (int k = 0; k < 4; ++k) cv::imwrite((dir / ("frame_" + std::to_string(k) + ".png")).string(), Numbered(k));
  std::ofstream((dir / "frame_4.png").string()) << "not a picture";
  cv::imwrite((dir / "frame_5.png").string(), Numbered(5));
  facetrack::InputSpec input;
  input.kind = facetrack::InputSpec::Kind::kImages;
  input.path = dir.string();
  const ReadAll direct = Read(input, 0);
  const ReadAll ahead = Read(input, 2);
  CHECK(direct.frames.size() == 4);
  CHECK(ahead.frames.size() == 4);
  CHECK(direct.error.find("frame_4.png: cannot read the image") != std::string::npos);
  CHECK(ahead.error == direct.error);
}

TEST_CASE("A source decoding ahead can be dropped before its end", "[tools][frames]") {
  const facetrack::InputSpec input = NumberedVideo("early", 40);
  facetrack::FrameSource source;
  std::string error;
  REQUIRE(source.Open(input, &error));
  source.StartDecodingAhead(3);
  cv::Mat frame;
  REQUIRE(source.Read(&frame, &error));
  CHECK(frame.size() == cv::Size(160, 120));
  // The destructor stops the thread that waits for room (no hang, no crash).
}

TEST_CASE("A source gives each frame in grey too, as the pipeline converts it, also decoding ahead",
          "[tools][frames]") {
  const facetrack::InputSpec input = NumberedVideo("grey", 12);
  for (int depth : {0, 2}) {
    INFO("depth " << depth);
    facetrack::FrameSource source;
    std::string error;
    REQUIRE(source.Open(input, &error));
    source.AlsoGrey();
    if (depth > 0) source.StartDecodingAhead(depth);
    cv::Mat frame, grey, expected;
    int frames = 0;
    while (source.Read(&frame, &error, nullptr, &grey)) {
      REQUIRE(grey.type() == CV_8UC1);
      cv::cvtColor(frame, expected, cv::COLOR_BGR2GRAY);
      CHECK(Same(grey, expected));
      ++frames;
    }
    CHECK(error.empty());
    CHECK(frames == 12);
  }
}
