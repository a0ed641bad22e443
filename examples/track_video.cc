// Tracks a video with the installed facetrack library: the CANDIDE-3 model,
// one Pipeline, and a frame at a time through Pipeline::Track.
//   track_video MODEL.wfm VIDEO [MAX_FRAMES]
// prints every tenth frame's pose and mouth opening, and a summary line.
// examples/CMakeLists.txt builds it against an installed facetrack
// (README: "Embedding").
#include <cstdio>
#include <cstdlib>
#include <string>

#include <opencv2/videoio.hpp>

#include <facetrack/core/wfm_parser.h>
#include <facetrack/trackers/pipeline.h>

int main(int argc, char** argv) {
  if (argc < 3) {
    std::fprintf(stderr, "usage: track_video MODEL.wfm VIDEO [MAX_FRAMES]\n");
    return 2;
  }
  // The pipeline keeps its own copy of the model.
  facetrack::CandideModel model;
  std::string error;
  if (!facetrack::LoadWfm(argv[1], &model, &error)) {
    std::fprintf(stderr, "%s\n", error.c_str());
    return 1;
  }
  // The defaults: a pinhole of one frame width's focal length (set
  // options.camera.fx, fy, cx, cy when the camera is known), the placement
  // on dlib's landmarks where the library was built with dlib, the eyebrows
  // tracked. options.use_mouth adds the mouth's four units.
  facetrack::PipelineOptions options;
  options.use_mouth = true;
  facetrack::Pipeline pipeline(model, options);
  if (!pipeline.Init(&error)) {  // Bad options, a missing cascade or landmark model.
    std::fprintf(stderr, "%s\n", error.c_str());
    return 1;
  }
  cv::VideoCapture video(argv[2]);
  if (!video.isOpened()) {
    std::fprintf(stderr, "%s: cannot open the video\n", argv[2]);
    return 1;
  }
  const int max_frames = argc > 3 ? std::atoi(argv[3]) : 0;
  const int jaw_drop = model.FindAnimationUnit("jaw_drop");
  int frames = 0, with_pose = 0;
  cv::Mat frame;
  while ((max_frames <= 0 || frames < max_frames) && video.read(frame)) {
    const facetrack::FrameResult r = pipeline.Track(frame);
    ++frames;
    if (r.status == facetrack::FrameStatus::kBadFrame) {
      std::fprintf(stderr, "frame %d: %s\n", r.frame, r.error.c_str());
      return 1;
    }
    if (!r.has_pose()) continue;  // No face yet, or the head lost in this frame.
    ++with_pose;
    if (r.frame % 10 == 1) {
      // Rotations in radians (the model's frame, docs/camera.md), scale and
      // position in pixels; the unit's intensity as CANDIDE-3 defines it.
      std::printf("frame %d: rx %.3f ry %.3f rz %.3f, scale %.1f px, at (%.1f, %.1f), jaw drop %.2f%s\n", r.frame,
                  r.pose.rx(), r.pose.ry(), r.pose.rz(), r.pose.scale(), r.pose.tx(), r.pose.ty(),
                  pipeline.animation()[jaw_drop], r.status == facetrack::FrameStatus::kPlaced ? " (placed)" : "");
    }
  }
  std::printf("track_video: %d frames, %d with a pose\n", frames, with_pose);
  return 0;
}
