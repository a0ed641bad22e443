#include <facetrack/test/catch.h>  // First: see the header.

#include <string>

#include <facetrack/tools/track/timings.h>

namespace {

facetrack::FrameResult Frame(double total_ms, double detect_ms, bool initialized) {
  facetrack::FrameResult r;
  r.timings.total_ms = total_ms;
  r.timings.detect_ms = detect_ms;
  r.status = initialized ? facetrack::FrameStatus::kPlaced
                         : (detect_ms == 0.0 ? facetrack::FrameStatus::kTracked : facetrack::FrameStatus::kNoPose);
  return r;
}

}  // namespace

TEST_CASE("Stage timings keep the first detection apart from re-detections", "[tools][timings]") {
  facetrack::StageTimings t;
  t.Add(Frame(40.0, 38.0, false));  // No face yet: part of the first detection.
  t.Add(Frame(50.0, 45.0, true));   // Placed.
  for (int i = 0; i < 5; ++i) t.Add(Frame(2.0, 0.0, false));
  t.Add(Frame(12.0, 10.0, false));  // Lost, not found: a re-detection frame.
  t.Add(Frame(14.0, 11.0, true));   // Found again.
  t.Add(Frame(3.0, 0.0, false));
  CHECK(t.Stats("first_detect").count == 2);
  CHECK(t.Stats("first_detect").max == 50.0);
  CHECK(t.Stats("detect_frames").count == 2);
  CHECK(t.Stats("detect_frames").max == 14.0);
  CHECK(t.Stats("detector").median == 11.0);
  CHECK(t.Stats("total").count == 6);
  CHECK(t.Stats("total").max == 3.0);
  const std::string md = t.Markdown();
  CHECK(md.find("| first detection: frames until the face is first placed | 2 |") != std::string::npos);
  CHECK(md.find("| re-detection frames: the detector after a loss | 2 |") != std::string::npos);
}

TEST_CASE("A drift check's frame stays a tracking frame, its check timed in a row of its own", "[tools][timings]") {
  facetrack::StageTimings t;
  t.Add(Frame(50.0, 45.0, true));  // Placed.
  for (int i = 0; i < 4; ++i) t.Add(Frame(2.0, 0.0, false));
  facetrack::FrameResult checked = Frame(4.0, 0.0, false);
  checked.drift_checked = true;
  checked.timings.drift_ms = 1.8;
  t.Add(checked);
  CHECK(t.Stats("total").count == 5);
  CHECK(t.Stats("total").max == 4.0);
  CHECK(t.Stats("detect_frames").count == 0);
  CHECK(t.Stats("drift").count == 1);
  CHECK(t.Stats("drift").median == 1.8);
  CHECK(t.Markdown().find("| drift checks (the frames with one) | 1 |") != std::string::npos);
}
