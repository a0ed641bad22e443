// make_batch_inputs GOOD_VIDEO OUT_DIR: writes the good and bad inputs of
// test/tools/batch_test.sh beside each other in OUT_DIR, from one good
// rendered video: the same frames as grey, colour and 16-bit image folders,
// a truncated and a corrupted copy, a text file and an empty file named as
// videos, a video without a face, an empty folder, a folder whose frames
// change size, a 1x1 frame, an 8000x6000 frame, and a long video.
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <random>
#include <string>
#include <vector>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

namespace fs = std::filesystem;

namespace {

std::vector<char> ReadBytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::vector<char>((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

void WriteBytes(const std::string& path, const std::vector<char>& bytes) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
}

void WriteFolder(const fs::path& dir, const std::vector<cv::Mat>& frames) {
  fs::create_directories(dir);
  for (size_t i = 0; i < frames.size(); ++i) {
    char name[32];
    std::snprintf(name, sizeof(name), "%04zu.png", i);
    cv::imwrite((dir / name).string(), frames[i]);
  }
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 3) {
    std::fprintf(stderr, "usage: make_batch_inputs GOOD_VIDEO OUT_DIR\n");
    return 2;
  }
  const std::string good = argv[1];
  const fs::path out = argv[2];
  fs::create_directories(out);
  cv::VideoCapture capture(good);
  std::vector<cv::Mat> frames;
  for (cv::Mat frame; capture.read(frame);) frames.push_back(frame.clone());
  if (frames.empty()) {
    std::fprintf(stderr, "make_batch_inputs: %s: no frames\n", good.c_str());
    return 1;
  }
  std::vector<cv::Mat> grey, deep;
  for (const cv::Mat& f : frames) {
    cv::Mat g, d;
    cv::cvtColor(f, g, cv::COLOR_BGR2GRAY);
    grey.push_back(g);
    f.convertTo(d, CV_16UC3, 257.0);
    deep.push_back(d);
  }
  WriteFolder(out / "colour", frames);
  WriteFolder(out / "grey", grey);
  WriteFolder(out / "sixteen_bit", deep);

  const std::vector<char> bytes = ReadBytes(good);
  WriteBytes((out / "truncated.avi").string(), std::vector<char>(bytes.begin(), bytes.begin() + bytes.size() * 55 / 100));
  std::vector<char> corrupt = bytes;
  std::mt19937 random(7);
  for (size_t i = corrupt.size() / 5; i < corrupt.size() * 3 / 5; ++i) corrupt[i] = static_cast<char>(random());
  WriteBytes((out / "corrupt.avi").string(), corrupt);
  std::ofstream(out / "not_a_video.mp4") << "this is text, not a video\n";
  std::ofstream(out / "zero_bytes.mp4");

  cv::VideoWriter no_face((out / "no_face.avi").string(), cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), 25,
                          frames[0].size());
  cv::RNG rng(3);
  for (int i = 0; i < 8; ++i) {
    cv::Mat noise(frames[0].size(), CV_8UC3);
    rng.fill(noise, cv::RNG::UNIFORM, 60, 200);
    cv::GaussianBlur(noise, noise, cv::Size(0, 0), 6.0);
    no_face.write(noise);
  }
  no_face.release();

  // A long video (the frames 30 times over), for the time limit.
  cv::VideoWriter long_video((out / "long.avi").string(), cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), 25,
                             frames[0].size());
  for (int repeat = 0; repeat < 30; ++repeat) {
    for (const cv::Mat& f : frames) long_video.write(f);
  }
  long_video.release();

  fs::create_directories(out / "empty_folder");
  cv::Mat small;
  cv::resize(frames[0], small, cv::Size(), 0.5, 0.5);
  WriteFolder(out / "size_change", {frames[0], small, frames[1]});
  WriteFolder(out / "one_pixel", {cv::Mat(1, 1, CV_8UC3, cv::Scalar(90, 100, 110))});
  cv::Mat huge;
  cv::resize(frames[0], huge, cv::Size(8000, 6000), 0, 0, cv::INTER_LINEAR);
  WriteFolder(out / "huge", {huge});
  std::printf("make_batch_inputs: wrote the inputs of %zu frames to %s\n", frames.size(), out.string().c_str());
  return 0;
}
