#include <facetrack/test/catch.h>  // First: see the header.

#include <algorithm>
#include <cmath>
#include <functional>
#include <memory>

#include <facetrack/test/trackers/render_helpers.h>
#include <facetrack/trackers/eyebrow_tracker.h>
#include <facetrack/trackers/landmark_detector.h>
#include <facetrack/trackers/mouth_tracker.h>
#include <facetrack/trackers/pipeline.h>
#include <facetrack/trackers/rectified_image.h>

using facetrack::Pose;
using facetrack::test::Animation;
using facetrack::test::Candide;
using facetrack::test::kWeak;
using facetrack::test::RenderAt;
using facetrack::test::SmoothFloat;

namespace {

constexpr double kDeg = facetrack::kRadiansPerDegree;  // 10 * kDeg: ten degrees.
const Pose kFrontal(0.0, 0.0, 0.0, 130.0, 320.0, 240.0);
const Eigen::Vector2d kNoBlur = Eigen::Vector2d::Zero();  // A still frame's motion blur (TrackEyebrow).

Eigen::Matrix3Xd Identity() {
  return Candide().Deform(facetrack::test::Face().identity, Eigen::VectorXd::Zero(Candide().animation_units.size()));
}

// The largest magnitude of the four mouth units in `alpha` (0 for a still mouth).
double LargestMouthUnit(const Eigen::VectorXd& alpha) {
  double largest = 0.0;
  for (const char* name : {"upper_lip_raiser", "jaw_drop", "lip_stretcher", "lip_corner_depressor"}) {
    largest = std::max(largest, std::abs(alpha[Candide().FindAnimationUnit(name)]));
  }
  return largest;
}

// The largest magnitude of the six eyebrow units in `alpha` (0 for still brows).
double LargestBrowUnit(const Eigen::VectorXd& alpha) {
  double largest = 0.0;
  for (const char* side : {"l", "r"}) {
    for (const char* part : {"i", "m", "o"}) {
      const std::string name = std::string("raise_") + side + "_" + part + "_eyebrow";
      largest = std::max(largest, std::abs(alpha[Candide().FindAnimationUnit(name)]));
    }
  }
  return largest;
}

// Where the Viola-Jones detection placed takeo_eyebrows_still's first frame:
// 4.5 % too large, 1.3 px right; the outer vertex then lies past the
// thinning end of his left brow.
const Pose kTakeoPlaced(0.0, 0.0, -0.0061, 135.84, 321.33, 240.52);

// One eyebrow's model made on `neutral` at `placed`, then `frames` copies
// of `frame` tracked at `pose` from *alpha (alpha of eq. 5, updated): the
// model, for its units.
facetrack::EyebrowModel TrackBrowOver(bool left, const facetrack::EyebrowTrackerOptions& options,
                                      const cv::Mat& neutral, const Pose& placed, const cv::Mat& frame,
                                      const Pose& pose, int frames, Eigen::VectorXd* alpha) {
  facetrack::EyebrowModel brow =
      facetrack::MakeEyebrowModel(Candide(), Identity(), left, neutral, placed, kWeak, options);
  REQUIRE(brow.valid);
  for (int f = 0; f < frames; ++f) {
    facetrack::TrackEyebrow(brow, Candide(), facetrack::test::Face().identity, frame, pose, kWeak, kNoBlur, options,
                            alpha);
  }
  return brow;
}

// Both eyebrows, their models made on `neutral` at `pose`, tracked over
// `frames` copies of `frame` with each outer unit starting at `outer_start`:
// the worst error against `truth` of the outer units, or of all (all_units).
double WorstBrowError(const facetrack::EyebrowTrackerOptions& options, const cv::Mat& neutral, const cv::Mat& frame,
                      const Pose& pose, const Eigen::VectorXd& truth, double outer_start, int frames, bool all_units) {
  double worst = 0.0;
  for (bool left : {true, false}) {
    Eigen::VectorXd alpha = Animation({});
    alpha[Candide().FindAnimationUnit(left ? "raise_l_o_eyebrow" : "raise_r_o_eyebrow")] = outer_start;
    const facetrack::EyebrowModel brow = TrackBrowOver(left, options, neutral, pose, frame, pose, frames, &alpha);
    for (int i = 0; i < (all_units ? 3 : 1); ++i) {
      worst = std::max(worst, std::abs(alpha[brow.units[i]] - truth[brow.units[i]]));
    }
  }
  return worst;
}

}  // namespace

TEST_CASE("The mouth tracker recovers a known opening of the jaw", "[trackers][mouth]") {
  const facetrack::MouthTrackerOptions options;
  const facetrack::MouthModel mouth =
      facetrack::MakeMouthModel(Candide(), Identity(), SmoothFloat(RenderAt(kFrontal)), kFrontal, kWeak, options);
  REQUIRE(mouth.valid);
  for (double truth : {0.15, 0.3}) {
    const cv::Mat frame = SmoothFloat(RenderAt(kFrontal, kWeak, Animation({{"jaw_drop", truth}})));
    Eigen::VectorXd alpha = Animation({});
    for (int f = 0; f < 8; ++f) {
      facetrack::TrackMouth(mouth, Candide(), facetrack::test::Face().identity, frame, kFrontal, kWeak,
                            Eigen::Vector2d::Zero(), 1.0, options, &alpha);
    }
    CHECK(alpha[mouth.au_jaw] == Approx(truth).margin(0.03));
  }
}

TEST_CASE("The mouth options refuse corner templates that may not fit", "[trackers][mouth]") {
  // In the 100 x 60 mouth the corners' centres sit 15 px inside the sides and
  // Harris may move them 4 px out: a 23 px template is always cut, 24 may not be.
  for (const int size : {23, 24}) {
    facetrack::MouthTrackerOptions options;
    options.corner_template_px = size;
    std::string error;
    const bool ok = options.Check(&error);
    INFO("corner template " << size << ": " << error);
    CHECK(ok == (size == 23));
    if (ok) {
      CHECK(facetrack::MakeMouthModel(Candide(), Identity(), SmoothFloat(RenderAt(kFrontal)), kFrontal, kWeak, options)
                .valid);
    } else {
      CHECK(error.find("corner_template_px 24") != std::string::npos);
    }
  }
}

TEST_CASE("The mouth options refuse lip templates that leave their half of the mouth", "[trackers][mouth]") {
  // 60 px high, 12 px templates: a gap of 18 px still fits in the 30 px half; 19 does not, nor a negative one.
  auto refusal = [](int gap) {
    facetrack::MouthTrackerOptions options;
    options.lip_template_gap_px = gap;
    std::string error;
    return options.Check(&error) ? std::string() : error;
  };
  CHECK(refusal(18).empty());
  CHECK_THAT(refusal(19), Catch::Matchers::Contains("lip_template_gap_px 19"));
  CHECK_THAT(refusal(-1), Catch::Matchers::Contains("lip_template_gap_px -1"));
}

TEST_CASE("The mouth tracker recovers all four units at once", "[trackers][mouth]") {
  const facetrack::MouthTrackerOptions options;
  const facetrack::MouthModel mouth =
      facetrack::MakeMouthModel(Candide(), Identity(), SmoothFloat(RenderAt(kFrontal)), kFrontal, kWeak, options);
  const Eigen::VectorXd truth =
      Animation({{"jaw_drop", 0.3}, {"lip_stretcher", 0.2}, {"lip_corner_depressor", 0.2}, {"upper_lip_raiser", 0.1}});
  const cv::Mat frame = SmoothFloat(RenderAt(kFrontal, kWeak, truth));
  Eigen::VectorXd alpha = Animation({});
  for (int f = 0; f < 8; ++f) {
    facetrack::TrackMouth(mouth, Candide(), facetrack::test::Face().identity, frame, kFrontal, kWeak,
                          Eigen::Vector2d::Zero(), 1.0, options, &alpha);
  }
  for (int unit : {mouth.au_upper, mouth.au_jaw, mouth.au_stretch, mouth.au_depress}) {
    INFO(Candide().animation_units[unit].column_name);
    CHECK(alpha[unit] == Approx(truth[unit]).margin(0.03));
  }
}

TEST_CASE("The mouth holds still through a change of light when its templates follow the light", "[trackers][mouth]") {
  // The whole frame at half its brightness (the synthetic set's light step
  // takes it to 0.65). eq. 42's zero-mean SSD then prefers windows of more
  // contrast, and the lips move though the face did not (0.05 here).
  const cv::Mat neutral = SmoothFloat(RenderAt(kFrontal));
  const cv::Mat dim = neutral * 0.5;
  const auto worst_unit = [&](bool follow_light) {
    facetrack::MouthTrackerOptions options;
    options.follow_light = follow_light;
    const facetrack::MouthModel mouth =
        facetrack::MakeMouthModel(Candide(), Identity(), neutral, kFrontal, kWeak, options);
    REQUIRE(mouth.valid);
    Eigen::VectorXd alpha = Animation({});
    for (int f = 0; f < 8; ++f) {
      facetrack::TrackMouth(mouth, Candide(), facetrack::test::Face().identity, dim, kFrontal, kWeak,
                            Eigen::Vector2d::Zero(), 0.5, options, &alpha);
    }
    return LargestMouthUnit(alpha);
  };
  const double followed = worst_unit(true), ignored = worst_unit(false);
  INFO("worst unit with the templates in the frame's light " << followed << ", in the first frame's " << ignored);
  CHECK(followed < 0.01);
  CHECK(ignored > 0.03);
}

TEST_CASE("The rectified mouth of a turned face matches its frontal view", "[trackers][rectified]") {
  const Eigen::Matrix3Xd shape = Identity();
  const facetrack::RectifiedRegion region(shape, Candide().triangles, Eigen::Vector2d(-0.35, -0.66),
                                          Eigen::Vector2d(0.35, -0.26), 100, 60);
  cv::Mat frontal, frontal_mask;
  region.Render(SmoothFloat(RenderAt(kFrontal)), shape, Candide().triangles, kFrontal, kWeak, &frontal, &frontal_mask);
  CHECK(cv::countNonZero(frontal_mask) > 0.9 * 100 * 60);
  for (const Pose& pose : {Pose(10 * kDeg, 0, 0, 120, 300, 250), Pose(0, 15 * kDeg, 5 * kDeg, 140, 330, 230),
                           Pose(-8 * kDeg, -15 * kDeg, -10 * kDeg, 130, 320, 240)}) {
    cv::Mat rectified, mask;
    region.Render(SmoothFloat(RenderAt(pose)), shape, Candide().triangles, pose, kWeak, &rectified, &mask);
    cv::Mat both = mask & frontal_mask;
    cv::Mat diff;
    cv::absdiff(rectified, frontal, diff);
    const double mean_abs = cv::mean(diff, both)[0];
    INFO("mean absolute difference " << mean_abs << " grey levels");
    // Resampling at another scale and angle, not the geometry, makes the difference.
    CHECK(mean_abs < 4.0);
  }
  // A model point and its rectified pixel map back and forth.
  const Eigen::Vector2d p(0.1, -0.4);
  CHECK((region.ToModel(region.ToPixel(p)) - p).norm() < 1e-12);
}

TEST_CASE("The eyebrow options refuse corner templates that cannot fit, and no more", "[trackers][eyebrows]") {
  // At 60 x 60 the corner parts' centres sit 6.9 px inside the sides: a 15 px
  // wide template cannot be cut there, a 14 px one can.
  const cv::Mat neutral = SmoothFloat(RenderAt(kFrontal));
  for (const int width : {14, 15}) {
    facetrack::EyebrowTrackerOptions options;
    options.size_px = 60;
    options.template_w_px = width;
    options.template_h_px = 17;
    std::string error;
    const bool ok = options.Check(&error);
    INFO("template width " << width << ": " << error);
    CHECK(ok == (width == 14));
    if (!ok) CHECK(error.find("template_w_px 15") != std::string::npos);
    for (const bool left : {true, false}) {
      CHECK(facetrack::MakeEyebrowModel(Candide(), Identity(), left, neutral, kFrontal, kWeak, options).valid == ok);
    }
  }
}

TEST_CASE("The eyebrow options refuse an outer inset outside 0 to 0.5 and a neutral recheck outside 0 to 1",
          "[trackers][eyebrows]") {
  const struct {
    double inset, recheck;
    const char* refused;  // The option the message names, or nullptr.
  } cases[] = {{0.0, 0.0, nullptr},
               {0.5, 1.0, nullptr},
               {-0.1, 0.5, "outer_inset"},
               {0.6, 0.5, "outer_inset"},
               {0.15, -0.1, "neutral_recheck"},
               {0.15, 1.5, "neutral_recheck"}};
  for (const auto& c : cases) {
    facetrack::EyebrowTrackerOptions options;
    options.outer_inset = c.inset;
    options.neutral_recheck = c.recheck;
    std::string error;
    const bool ok = options.Check(&error);
    INFO("inset " << c.inset << ", recheck " << c.recheck << ": " << error);
    CHECK(ok == (c.refused == nullptr));
    if (c.refused) CHECK(error.find(c.refused) != std::string::npos);
  }
}

TEST_CASE("The eyebrow tracker recovers a known raise of each part", "[trackers][eyebrows]") {
  const facetrack::EyebrowTrackerOptions options;
  const cv::Mat neutral = SmoothFloat(RenderAt(kFrontal));
  const facetrack::EyebrowModel left =
      facetrack::MakeEyebrowModel(Candide(), Identity(), true, neutral, kFrontal, kWeak, options);
  const facetrack::EyebrowModel right =
      facetrack::MakeEyebrowModel(Candide(), Identity(), false, neutral, kFrontal, kWeak, options);
  REQUIRE(left.valid);
  REQUIRE(right.valid);
  const Eigen::VectorXd truth = Animation({{"raise_l_i_eyebrow", 0.06},
                                           {"raise_l_m_eyebrow", 0.05},
                                           {"raise_l_o_eyebrow", 0.03},
                                           {"raise_r_i_eyebrow", -0.04},
                                           {"raise_r_m_eyebrow", -0.03},
                                           {"raise_r_o_eyebrow", -0.02}});
  const cv::Mat frame = SmoothFloat(RenderAt(kFrontal, kWeak, truth));
  Eigen::VectorXd alpha = Animation({});
  for (int f = 0; f < 5; ++f) {
    for (const facetrack::EyebrowModel* brow : {&left, &right}) {
      facetrack::TrackEyebrow(*brow, Candide(), facetrack::test::Face().identity, frame, kFrontal, kWeak, kNoBlur,
                              options, &alpha);
    }
  }
  for (const facetrack::EyebrowModel* brow : {&left, &right}) {
    for (int unit : brow->units) {
      INFO(Candide().animation_units[unit].column_name);
      CHECK(alpha[unit] == Approx(truth[unit]).margin(0.01));
    }
  }
}

TEST_CASE("The outer eyebrow parts follow their brows under a model placed 4.5 % too large", "[trackers][eyebrows]") {
  const cv::Mat neutral = SmoothFloat(RenderAt(kFrontal));
  const Eigen::VectorXd truth = Animation({{"raise_l_o_eyebrow", 0.05}, {"raise_r_o_eyebrow", 0.05}});
  const cv::Mat frame = SmoothFloat(RenderAt(kFrontal, kWeak, truth));
  const auto outer_error = [&](double inset) {
    facetrack::EyebrowTrackerOptions options;
    options.outer_inset = inset;
    return WorstBrowError(options, neutral, frame, kTakeoPlaced, truth, 0.0, 10, false);
  };
  const double at_default = outer_error(facetrack::EyebrowTrackerOptions().outer_inset);
  const double at_vertex = outer_error(0.0);
  INFO("outer part's error: " << at_default << " moved in, " << at_vertex << " at the vertex");
  CHECK(at_default < 0.01);
  CHECK(at_default < at_vertex);
}

TEST_CASE("A glasses rim under the brow is painted out, the templates cut above it, and the brows follow",
          "[trackers][eyebrows]") {
  // Dark rims 4 px thick, their top bars just under the brows; the head
  // turned a little, so that the rims, in front of the face, shift against it.
  const facetrack::Glasses dark{facetrack::GlassesStyle::kDark, false};
  const Pose turned(4 * kDeg, -6 * kDeg, 0.0, 130.0, 320.0, 240.0);
  const Eigen::VectorXd truth = Animation({{"raise_l_i_eyebrow", 0.05},
                                           {"raise_l_m_eyebrow", 0.05},
                                           {"raise_l_o_eyebrow", 0.04},
                                           {"raise_r_i_eyebrow", -0.04},
                                           {"raise_r_m_eyebrow", -0.05},
                                           {"raise_r_o_eyebrow", -0.03}});
  const cv::Mat neutral = SmoothFloat(facetrack::test::RenderWithGlasses(dark, kFrontal));
  const cv::Mat frame = SmoothFloat(facetrack::test::RenderWithGlasses(dark, turned, kWeak, truth));
  const facetrack::EyebrowTrackerOptions options;
  for (bool left : {true, false}) {
    INFO((left ? "left" : "right"));
    CHECK(facetrack::MakeEyebrowModel(Candide(), Identity(), left, neutral, kFrontal, kWeak, options).rim_row >= 0);
    // No glasses, no rim.
    CHECK(facetrack::MakeEyebrowModel(Candide(), Identity(), left, SmoothFloat(RenderAt(kFrontal)), kFrontal, kWeak,
                                      options)
              .rim_row == -1);
  }
  // The brows tracked from neutral at the turned pose, all six units.
  auto worst = [&](const facetrack::EyebrowTrackerOptions& o) {
    double error = 0.0;
    for (bool left : {true, false}) {
      Eigen::VectorXd alpha = Animation({});
      const facetrack::EyebrowModel brow = TrackBrowOver(left, o, neutral, kFrontal, frame, turned, 8, &alpha);
      for (int unit : brow.units) error = std::max(error, std::abs(alpha[unit] - truth[unit]));
    }
    return error;
  };
  facetrack::EyebrowTrackerOptions no_removal = options;
  no_removal.rim_coverage = 0.0;
  facetrack::EyebrowTrackerOptions on_the_parts = options;
  on_the_parts.rim_clearance_px = 0;
  const double with_removal = worst(options), without = worst(no_removal), on_parts = worst(on_the_parts);
  INFO("worst unit error: " << with_removal << " with the rim painted out and the templates above it, " << on_parts
                            << " with them on the parts, " << without << " without either");
  CHECK(with_removal < 0.005);
  CHECK(on_parts > 3.0 * with_removal);  // 0.014 here: the rim's sides in the outer parts' templates.
  CHECK(without > 2.0 * with_removal);
}

TEST_CASE("Beyond 25 degrees of yaw the far brow's outer part keeps its unit", "[trackers][eyebrows]") {
  // The head turned 40 degrees to the image right: the subject's left brow
  // turns away, and its outer part lies on the side of the head, where the
  // fit reads a raise or a frown that is not there.
  const Pose turned(0.0, 40 * kDeg, 0.0, 130.0, 320.0, 240.0);
  const cv::Mat neutral = SmoothFloat(RenderAt(kFrontal));
  const cv::Mat frame = SmoothFloat(RenderAt(turned));
  const auto outer_units = [&](double max_yaw_rad) {
    facetrack::EyebrowTrackerOptions options;
    options.max_yaw_rad = max_yaw_rad;
    Eigen::Vector2d outer;  // The left brow's, the right brow's.
    for (bool left : {true, false}) {
      Eigen::VectorXd alpha = Animation({});
      const facetrack::EyebrowModel brow = TrackBrowOver(left, options, neutral, kFrontal, frame, turned, 5, &alpha);
      outer[left ? 0 : 1] = alpha[brow.units[0]];
    }
    return outer;
  };
  const Eigen::Vector2d held = outer_units(facetrack::EyebrowTrackerOptions().max_yaw_rad);
  const Eigen::Vector2d free = outer_units(kDeg * 90);
  INFO("outer units (left, right) with the rule " << held.transpose() << ", without " << free.transpose());
  CHECK(std::abs(free[0]) > 0.03);    // What the rule is for: -0.045 here.
  CHECK(held[0] == 0.0);              // Held where it was.
  CHECK(held[1] == Approx(free[1]));  // The near brow is tracked as ever...
  CHECK(std::abs(held[1]) < 0.02);    // ...and stays neutral.
}

TEST_CASE("An eyebrow part lifted to its bound comes back through the fit from neutral", "[trackers][eyebrows]") {
  // The outer parts raised to the bound (as an occluder dragged Takeo's left
  // one) in front of neutral brows, under the Viola-Jones placement.
  const cv::Mat frame = SmoothFloat(RenderAt(kFrontal));
  const auto after_frames = [&](double recheck) {
    facetrack::EyebrowTrackerOptions options;
    options.neutral_recheck = recheck;
    return WorstBrowError(options, frame, frame, kTakeoPlaced, Animation({}), options.raise_max, 5, true);
  };
  const double with = after_frames(facetrack::EyebrowTrackerOptions().neutral_recheck);
  const double without = after_frames(0.0);
  INFO("worst unit after five frames: " << with << " with the fit from neutral, " << without << " without");
  CHECK(with < 0.01);
  CHECK(without > 0.05);  // Stuck: what the second fit is for.
}

TEST_CASE("The eyebrow estimate recovers within ten frames of a wrong one", "[trackers][eyebrows][pipeline]") {
  facetrack::Pipeline pipeline(Candide(), facetrack::test::WeakOptions());
  std::string error;
  REQUIRE(pipeline.Init(&error));
  const Eigen::VectorXd raised = Animation({{"raise_l_i_eyebrow", 0.05},
                                            {"raise_l_m_eyebrow", 0.05},
                                            {"raise_l_o_eyebrow", 0.05},
                                            {"raise_r_i_eyebrow", 0.05},
                                            {"raise_r_m_eyebrow", 0.05},
                                            {"raise_r_o_eyebrow", 0.05}});
  const int unit = Candide().FindAnimationUnit("raise_l_m_eyebrow");
  for (int f = 0; f < 3; ++f) REQUIRE(pipeline.Track(RenderAt(kFrontal)).has_pose());
  for (int f = 0; f < 6; ++f) REQUIRE(pipeline.Track(RenderAt(kFrontal, kWeak, raised)).has_pose());
  CHECK(pipeline.animation()[unit] == Approx(0.05).margin(0.015));
  // One wrong frame: the brows flash far down for a single frame (a glitch of
  // the video) and drag the estimate with them.
  const Eigen::VectorXd lowered = Animation({{"raise_l_i_eyebrow", -0.1},
                                             {"raise_l_m_eyebrow", -0.1},
                                             {"raise_l_o_eyebrow", -0.1},
                                             {"raise_r_i_eyebrow", -0.1},
                                             {"raise_r_m_eyebrow", -0.1},
                                             {"raise_r_o_eyebrow", -0.1}});
  pipeline.Track(RenderAt(kFrontal, kWeak, lowered));
  const double off = std::abs(pipeline.animation()[unit] - 0.05);
  // Then the raised brows again: back within ten frames.
  int recovered_after = -1;
  for (int f = 1; f <= 10 && recovered_after < 0; ++f) {
    pipeline.Track(RenderAt(kFrontal, kWeak, raised));
    if (std::abs(pipeline.animation()[unit] - 0.05) < 0.015) recovered_after = f;
  }
  INFO("error after the wrong frame " << off);
  CHECK(off > 0.015);           // The disturbance did throw it off...
  CHECK(recovered_after >= 1);  // ...and it came back.
  CHECK(recovered_after <= 10);
}

TEST_CASE("Black frames while the mouth is tracked stop no track and move no unit", "[trackers][mouth][pipeline]") {
  // A fade to black, or a hand over the lens: no light to follow, and no
  // mouth. The light's gain about the mouth is then not taken (it would be
  // 0), and the face after the black frames is tracked as before them.
  facetrack::PipelineOptions options = facetrack::test::WeakOptions();
  options.use_mouth = true;
  facetrack::Pipeline pipeline(Candide(), options);
  std::string error;
  REQUIRE(pipeline.Init(&error));
  const cv::Mat face = RenderAt(kFrontal);
  for (int f = 0; f < 3; ++f) REQUIRE(pipeline.Track(face).has_pose());
  const cv::Mat black = cv::Mat::zeros(face.size(), face.type());
  for (int f = 0; f < 3; ++f) pipeline.Track(black);
  bool tracked_again = false;
  for (int f = 0; f < 10 && !tracked_again; ++f) tracked_again = pipeline.Track(face).has_pose();
  CHECK(tracked_again);
  CHECK(LargestMouthUnit(pipeline.animation()) < 0.05);
}

TEST_CASE("The mouth estimate recovers within ten frames of a wrong one", "[trackers][mouth][pipeline]") {
  const int jaw = Candide().FindAnimationUnit("jaw_drop");
  const Eigen::VectorXd open = Animation({{"jaw_drop", 0.2}});
  // One wrong frame: the mouth flashes wider open for a single frame and
  // drags the estimate with it (the lip it followed then lies in the gap of
  // the model's lips, which the rectified image does not show), or so wide
  // that its lip leaves the search and the match goes astray.
  // With the hold of a part taken for hidden (the default) and without it:
  // with it, the 1.2 flash, whose lip no round finds, does not throw the
  // estimate off at all.
  const std::pair<bool, double> cases[] = {{true, 0.5},  {true, 0.7},  {true, 1.2},
                                           {false, 0.5}, {false, 0.7}, {false, 1.2}};
  for (const auto& [hold, glitch] : cases) {
    facetrack::PipelineOptions options = facetrack::test::WeakOptions();
    options.use_mouth = true;
    // The eyes' placement and eq. 18's lip line, on which the hold's
    // glitches were chosen: the landmarks' mouth unit starts the jaw
    // elsewhere (docs/placement.md).
    options.init.use_landmarks = false;
    if (!hold) options.mouth.hold_ratio = 0.0;
    facetrack::Pipeline pipeline(Candide(), options);
    std::string error;
    REQUIRE(pipeline.Init(&error));
    for (int f = 0; f < 3; ++f) REQUIRE(pipeline.Track(RenderAt(kFrontal)).has_pose());
    for (int f = 0; f < 6; ++f) REQUIRE(pipeline.Track(RenderAt(kFrontal, kWeak, open)).has_pose());
    CHECK(pipeline.animation()[jaw] == Approx(0.2).margin(0.05));
    pipeline.Track(RenderAt(kFrontal, kWeak, Animation({{"jaw_drop", glitch}})));
    const double off = std::abs(pipeline.animation()[jaw] - 0.2);
    int recovered_after = -1;
    for (int f = 1; f <= 10 && recovered_after < 0; ++f) {
      pipeline.Track(RenderAt(kFrontal, kWeak, open));
      if (std::abs(pipeline.animation()[jaw] - 0.2) < 0.05) recovered_after = f;
    }
    INFO((hold ? "held" : "not held") << ", glitch " << glitch << ": error after the wrong frame " << off
                                      << ", recovered after " << recovered_after);
    if (hold && glitch > 1.0) {
      CHECK(off < 0.05);  // Taken for hidden: the estimate stayed.
      continue;
    }
    CHECK(off > 0.05);            // The disturbance did throw it off...
    CHECK(recovered_after >= 1);  // ...and it came back.
    CHECK(recovered_after <= 10);
  }
}

TEST_CASE("The mouth options refuse a negative hold or an empty history", "[trackers][mouth]") {
  const auto refusal = [](double ratio, double floor, int history) {
    facetrack::MouthTrackerOptions options;
    options.hold_ratio = ratio;
    options.hold_floor = floor;
    options.hold_history = history;
    std::string error;
    return options.Check(&error) ? std::string() : error;
  };
  CHECK(refusal(0.0, 0.0, 1).empty());
  CHECK(refusal(6.0, 0.3, 50).empty());
  for (const std::string& error : {refusal(-1.0, 0.3, 50), refusal(6.0, -0.1, 50), refusal(6.0, 0.3, 0)}) {
    CHECK(error.find("hold_") != std::string::npos);
  }
}

TEST_CASE("A mouth hidden by an occluder keeps its units, and follows again after it", "[trackers][mouth][pipeline]") {
  const Eigen::VectorXd truth = Animation({{"jaw_drop", 0.2}, {"lip_stretcher", 0.15}});
  const cv::Mat visible = RenderAt(kFrontal, kWeak, truth);
  // A textured patch (the background's) over the mouth and chin.
  cv::Mat hidden = visible.clone();
  cv::Mat texture;
  facetrack::test::Face().background(cv::Rect(40, 300, 120, 60)).convertTo(texture, CV_8UC3);
  texture.copyTo(hidden(cv::Rect(260, 270, 120, 60)));
  const auto worst_error = [&](double hold_ratio, double* after) {
    facetrack::PipelineOptions options = facetrack::test::WeakOptions();
    options.use_mouth = true;
    // The eyes' placement, on which the hold was measured: from the
    // landmarks' start the visible mouth's units are 0.058 off here, not
    // within 0.05 (docs/notes/2026-12-18-placement.md).
    options.init.use_landmarks = false;
    options.mouth.hold_ratio = hold_ratio;
    options.mouth.cover_ratio = 0.0;  // The parts' hold alone (the cover: the test below).
    facetrack::Pipeline pipeline(Candide(), options);
    std::string error;
    REQUIRE(pipeline.Init(&error));
    for (int f = 0; f < 3; ++f) REQUIRE(pipeline.Track(RenderAt(kFrontal)).has_pose());
    for (int f = 0; f < 20; ++f) REQUIRE(pipeline.Track(visible).has_pose());
    const auto unit_error = [&] {
      double e = 0.0;
      for (const char* name : {"upper_lip_raiser", "jaw_drop", "lip_stretcher", "lip_corner_depressor"}) {
        const int unit = Candide().FindAnimationUnit(name);
        e = std::max(e, std::abs(pipeline.animation()[unit] - truth[unit]));
      }
      return e;
    };
    REQUIRE(unit_error() < 0.05);
    double worst = 0.0;
    for (int f = 0; f < 10; ++f) {
      pipeline.Track(hidden);
      worst = std::max(worst, unit_error());
    }
    for (int f = 0; f < 5; ++f) pipeline.Track(visible);
    *after = unit_error();
    return worst;
  };
  double after_held = 0.0, after_free = 0.0;
  const double held = worst_error(facetrack::MouthTrackerOptions().hold_ratio, &after_held);
  const double free = worst_error(0.0, &after_free);
  INFO("worst unit error while hidden: " << held << " held, " << free << " without the hold; after: " << after_held
                                         << ", " << after_free);
  CHECK(held < 0.05);
  CHECK(free > 0.1);  // What the hold prevents.
  CHECK(after_held < 0.05);
}

TEST_CASE("A mouth an occluder slides over from the side is held from before it reached the lips",
          "[trackers][mouth][pipeline]") {
  const Eigen::VectorXd truth = Animation({{"jaw_drop", 0.2}, {"lip_stretcher", 0.15}});
  const cv::Mat visible = RenderAt(kFrontal, kWeak, truth);
  // The background's texture sliding in from the image left over the lower
  // face (the nose's tip to the chin), 8 px a frame, as a hand would, until
  // it covers the mouth to past its middle.
  cv::Mat texture;
  facetrack::test::Face().background(cv::Rect(20, 300, 160, 100)).convertTo(texture, CV_8UC3);
  const auto covered_to = [&](int right) {
    cv::Mat frame = visible.clone();
    const int left = right - texture.cols;
    const cv::Rect on_frame = cv::Rect(left, 250, texture.cols, texture.rows) & cv::Rect(0, 0, 640, 480);
    texture(cv::Rect(on_frame.x - left, 0, on_frame.width, on_frame.height)).copyTo(frame(on_frame));
    return frame;
  };
  const auto worst_error = [&](double cover_ratio, int* covered_frames) {
    facetrack::PipelineOptions options = facetrack::test::WeakOptions();
    options.use_mouth = true;
    options.init.use_landmarks = false;  // As the test above.
    options.mouth.cover_ratio = cover_ratio;
    facetrack::Pipeline pipeline(Candide(), options);
    std::string error;
    REQUIRE(pipeline.Init(&error));
    for (int f = 0; f < 3; ++f) REQUIRE(pipeline.Track(RenderAt(kFrontal)).has_pose());
    for (int f = 0; f < 30; ++f) REQUIRE(pipeline.Track(visible).has_pose());  // Past the cover's warm-up.
    double worst = 0.0;
    *covered_frames = 0;
    for (int right = 230; right <= 350; right += 8) {
      const facetrack::FrameResult r = pipeline.Track(covered_to(right));
      *covered_frames += r.mouth_covered;
      for (const char* name : {"upper_lip_raiser", "jaw_drop", "lip_stretcher", "lip_corner_depressor"}) {
        const int unit = Candide().FindAnimationUnit(name);
        worst = std::max(worst, std::abs(pipeline.animation()[unit] - truth[unit]));
      }
    }
    return worst;
  };
  int covered = 0, never = 0;
  const double held = worst_error(facetrack::MouthTrackerOptions().cover_ratio, &covered);
  const double free = worst_error(0.0, &never);
  INFO("worst unit error while it slides in: " << held << " with the cover (" << covered << " of 16 frames covered), "
                                               << free << " without");
  CHECK(held < 0.05);
  CHECK(covered > 0);
  CHECK(never == 0);
  CHECK(free > 2.0 * held);
}

TEST_CASE("MouthSurround takes the points about the mouth that its units do not move", "[trackers][mouth]") {
  const facetrack::CandideModel& m = Candide();
  const Eigen::Matrix3Xd shape =
      m.Deform(facetrack::test::Face().identity, Eigen::VectorXd::Zero(m.animation_units.size()));
  const cv::Mat frame = SmoothFloat(RenderAt(kFrontal));
  const facetrack::MouthModel mouth = facetrack::MakeMouthModel(m, shape, frame, kFrontal, kWeak, {});
  REQUIRE(mouth.valid);
  const facetrack::HeadTemplate head =
      facetrack::ExtractHeadTemplate(frame, shape, m.triangles, kFrontal, kWeak, facetrack::HeadTemplateOptions());
  std::vector<bool> moved(m.NumVertices(), false);
  for (const char* name : {"upper_lip_raiser", "jaw_drop", "lip_stretcher", "lip_corner_depressor"}) {
    for (const auto& [vertex, delta] : m.animation_units[m.FindAnimationUnit(name)].displacements) moved[vertex] = true;
  }
  const std::vector<int> surround = facetrack::MouthSurround(mouth, head, shape, m.triangles, moved, 0.5);
  const std::vector<int> none = facetrack::MouthSurround(mouth, head, shape, m.triangles, moved, 0.0);
  INFO(surround.size() << " of " << head.size() << " template points about the mouth, " << none.size()
                       << " inside its region");
  CHECK(surround.size() >= 20);
  CHECK(static_cast<int>(surround.size()) < head.size() / 3);
  CHECK(none.size() < surround.size());
  const Eigen::Vector2d a = mouth.region.ToModel(Eigen::Vector2d::Zero());
  const Eigen::Vector2d b = mouth.region.ToModel(Eigen::Vector2d(mouth.region.cols(), mouth.region.rows()));
  const Eigen::Vector2d size = (a - b).cwiseAbs();
  for (int i : surround) {
    const Eigen::Vector3i& t = m.triangles[head.points[i].triangle];
    CHECK_FALSE((moved[t[0]] || moved[t[1]] || moved[t[2]]));
    const Eigen::Vector2d xy = head.points[i].On(shape, m.triangles).head<2>();
    CHECK(xy.x() >= a.cwiseMin(b).x() - 0.5 * size.x() - 1e-9);
    CHECK(xy.x() <= a.cwiseMax(b).x() + 0.5 * size.x() + 1e-9);
  }
}

TEST_CASE("MouthSimilarityMap equals MouthSimilarity at every corner", "[trackers][mouth]") {
  cv::Mat image(60, 100, CV_32FC1);
  cv::randu(image, 0.0, 255.0);
  cv::GaussianBlur(image, image, cv::Size(0, 0), 1.5);
  const cv::Mat templ = image(cv::Rect(40, 20, 30, 12)).clone() + 7.0f;  // An offset the zero mean removes.
  const cv::Rect corners(30, 8, 21, 29);
  const cv::Rect area(30, 8, 21 + templ.cols - 1, 29 + templ.rows - 1);
  cv::Scalar mean, stddev;
  cv::meanStdDev(image(area), mean, stddev);
  const double area_sum_sq = stddev[0] * stddev[0] * area.area();
  const cv::Mat map = facetrack::MouthSimilarityMap(templ, image, corners, area_sum_sq, area.area());
  REQUIRE(map.rows == corners.height);
  REQUIRE(map.cols == corners.width);
  double worst = 0.0;
  for (int j = 0; j < corners.height; ++j) {
    for (int i = 0; i < corners.width; ++i) {
      const double direct =
          facetrack::MouthSimilarity(templ, image, corners.x + i, corners.y + j, area_sum_sq, area.area());
      worst = std::max(worst, std::abs(map.at<double>(j, i) - direct));
    }
  }
  // The values are of order 1; the sums' cancellation in float leaves ~1e-6.
  CHECK(worst < 1e-4);
  // The template's own place is the minimum, and it is 0 there.
  cv::Point at;
  cv::minMaxLoc(map, nullptr, nullptr, &at, nullptr);
  CHECK(at == cv::Point(40 - corners.x, 20 - corners.y));
  CHECK(map.at<double>(at) < 1e-4);
}

TEST_CASE("A line's blur spreads a point evenly along the line and keeps its mass", "[trackers][mouth]") {
  cv::Mat point = cv::Mat::zeros(21, 21, CV_32FC1);
  point.at<float>(10, 10) = 1.0f;
  // Along x by 6 px: 7 samples a pixel apart, centred, on row 10 only.
  const cv::Mat along_x = facetrack::BlurAlong(point, Eigen::Vector2d(6.0, 0.0));
  CHECK(cv::sum(along_x)[0] == Approx(1.0).epsilon(1e-5));
  for (int c = 7; c <= 13; ++c) CHECK(along_x.at<float>(10, c) == Approx(1.0 / 7.0).epsilon(1e-4));
  CHECK(cv::sum(along_x.row(10))[0] == Approx(1.0).epsilon(1e-5));
  // A diagonal one keeps its centre and spreads along the line: its 7
  // points over L = 4 sqrt 2 have the second moment L^2 (n + 1) / (12 (n - 1))
  // = 3.56 along it; their bilinear split adds a little in both directions.
  const cv::Mat diagonal = facetrack::BlurAlong(point, Eigen::Vector2d(4.0, 4.0));
  double mass = 0, mx = 0, my = 0, along = 0, across = 0;
  for (int r = 0; r < 21; ++r) {
    for (int c = 0; c < 21; ++c) {
      const double w = diagonal.at<float>(r, c), u = (c - 10 + r - 10) / std::sqrt(2.0),
                   v = (c - 10 - (r - 10)) / std::sqrt(2.0);
      mass += w;
      mx += w * (c - 10);
      my += w * (r - 10);
      along += w * u * u;
      across += w * v * v;
    }
  }
  CHECK(mass == Approx(1.0).epsilon(1e-5));
  CHECK(std::abs(mx) < 1e-5);
  CHECK(std::abs(my) < 1e-5);
  CHECK(along == Approx(32.0 * 8.0 / 72.0).margin(0.2));
  CHECK(across < 0.2);
  // Under half a pixel: the image as it is.
  CHECK(cv::norm(facetrack::BlurAlong(point, Eigen::Vector2d(0.3, 0.2)), point, cv::NORM_INF) == 0.0);
}

TEST_CASE("The mouth's blur is the shutter's share of its motion, in rectified pixels", "[trackers][mouth]") {
  const facetrack::MouthTrackerOptions options;
  const facetrack::MouthModel mouth =
      facetrack::MakeMouthModel(Candide(), Identity(), SmoothFloat(RenderAt(kFrontal)), kFrontal, kWeak, options);
  REQUIRE(mouth.valid);
  // Weak perspective at 130 px a model unit: a rectified pixel is step * 130
  // image pixels. 10 px down in the image is 5 px of exposure, down the rows.
  const Pose down(0.0, 0.0, 0.0, 130.0, 320.0, 250.0);
  const Eigen::Vector2d blur = facetrack::MouthBlur(mouth, Identity(), kFrontal, down, kWeak, 0.5);
  CHECK(std::abs(blur.x()) < 1e-6);
  CHECK(blur.y() == Approx(5.0 / (mouth.region.step().y() * 130.0)).epsilon(1e-3));
  // 8 px to the image left: along the rows' other axis, negative.
  const Pose left(0.0, 0.0, 0.0, 130.0, 312.0, 240.0);
  const Eigen::Vector2d sideways = facetrack::MouthBlur(mouth, Identity(), kFrontal, left, kWeak, 0.5);
  CHECK(sideways.x() == Approx(-4.0 / (mouth.region.step().x() * 130.0)).epsilon(1e-3));
  CHECK(std::abs(sideways.y()) < 1e-6);
  CHECK(facetrack::MouthBlur(mouth, Identity(), kFrontal, down, kWeak, 0.0).norm() == 0.0);
}

TEST_CASE("A still mouth cut from a frame blurred by the head's motion stays still once sharp", "[trackers][mouth]") {
  // The first frame taken while the head moves down 20 px a frame, the
  // shutter open 0.6 of it: 13 views 1 px apart over 12 px, averaged (a
  // continuous exposure at this resolution). Then the head stops, and the
  // frame is sharp; the mouth never moves.
  cv::Mat sum = cv::Mat::zeros(480, 640, CV_32FC3);
  for (int k = -6; k <= 6; ++k) {
    cv::Mat view;
    RenderAt(Pose(0.0, 0.0, 0.0, 130.0, 320.0, 240.0 + k)).convertTo(view, CV_32FC3);
    sum += view / 13.0;
  }
  cv::Mat blurred;
  sum.convertTo(blurred, CV_8UC3);
  const facetrack::MouthTrackerOptions options;
  facetrack::MouthModel mouth =
      facetrack::MakeMouthModel(Candide(), Identity(), SmoothFloat(blurred), kFrontal, kWeak, options);
  REQUIRE(mouth.valid);
  const cv::Mat sharp = SmoothFloat(RenderAt(kFrontal));
  const auto worst_unit = [&](const Eigen::Vector2d& initial_blur) {
    mouth.initial_blur = initial_blur;
    Eigen::VectorXd alpha = Animation({});
    for (int f = 0; f < 5; ++f) {
      facetrack::TrackMouth(mouth, Candide(), facetrack::test::Face().identity, sharp, kFrontal, kWeak,
                            Eigen::Vector2d::Zero(), 1.0, options, &alpha);
    }
    double worst = 0.0;
    for (int unit : {mouth.au_upper, mouth.au_jaw, mouth.au_stretch, mouth.au_depress}) {
      worst = std::max(worst, std::abs(alpha[unit]));
      UNSCOPED_INFO(Candide().animation_units[unit].column_name << " " << alpha[unit]);
    }
    return worst;
  };
  // The initial frame's blur as the pipeline measures it: 12 image px along the rows.
  const Eigen::Vector2d measured(0.0, 12.0 / (mouth.region.step().y() * 130.0));
  const double compensated = worst_unit(measured), ignored = worst_unit(Eigen::Vector2d::Zero());
  INFO("worst unit: " << compensated << " compensated, " << ignored << " not");
  CHECK(compensated < 0.03);
  CHECK(ignored > 2.0 * compensated);
}

TEST_CASE("Mouth corners estimated far out come back through the search from neutral corners", "[trackers][mouth]") {
  const cv::Mat neutral = SmoothFloat(RenderAt(kFrontal));
  const auto after = [&](bool recheck, double stretch_start, double depress_start) {
    facetrack::MouthTrackerOptions options;
    options.recheck_neutral_corners = recheck;
    const facetrack::MouthModel mouth =
        facetrack::MakeMouthModel(Candide(), Identity(), neutral, kFrontal, kWeak, options);
    REQUIRE(mouth.valid);
    Eigen::VectorXd alpha = Animation({{"lip_stretcher", stretch_start}, {"lip_corner_depressor", depress_start}});
    for (int f = 0; f < 3; ++f) {
      facetrack::TrackMouth(mouth, Candide(), facetrack::test::Face().identity, neutral, kFrontal, kWeak,
                            Eigen::Vector2d::Zero(), 1.0, options, &alpha);
    }
    return std::max(std::abs(alpha[mouth.au_stretch]), std::abs(alpha[mouth.au_depress]));
  };
  // The still mouth, its corners' units thrown to opposite bounds: the
  // corners rendered there lie past their searches, and from there the
  // rounds alone do not come back (they stay at 1 and 0.79).
  for (const auto& [stretch, depress] : {std::pair{1.0, -1.0}, std::pair{-1.0, 1.0}}) {
    const double with = after(true, stretch, depress), without = after(false, stretch, depress);
    INFO("stretcher " << stretch << ", depressor " << depress << ": worst " << with << " with the recheck, " << without
                      << " without");
    CHECK(with < 0.03);
    CHECK(without > 0.2);
  }
}

TEST_CASE("With both lips hidden the mouth's corners hold their units too", "[trackers][mouth]") {
  const facetrack::MouthTrackerOptions options;
  const cv::Mat neutral = SmoothFloat(RenderAt(kFrontal));
  const facetrack::MouthModel mouth =
      facetrack::MakeMouthModel(Candide(), Identity(), neutral, kFrontal, kWeak, options);
  REQUIRE(mouth.valid);
  // The background's texture over the lips, between the corners' inner
  // thirds: the corners stay in view.
  const facetrack::PoseCamera<double> view(kFrontal.data(), kWeak);
  const Eigen::Vector2d left = view.Project(Eigen::Vector3d(Identity().col(31))),
                        right = view.Project(Eigen::Vector3d(Identity().col(64))),
                        upper = view.Project(Eigen::Vector3d(Identity().col(87))),
                        lower = view.Project(Eigen::Vector3d(Identity().col(40)));
  const double x0 = std::min(left.x(), right.x()), x1 = std::max(left.x(), right.x());
  const cv::Rect lips(cvRound(x0 + (x1 - x0) / 3), cvRound(upper.y() - 12), cvRound((x1 - x0) / 3),
                      cvRound(lower.y() - upper.y() + 24));
  cv::Mat covered = RenderAt(kFrontal);
  cv::Mat texture;
  facetrack::test::Face().background(cv::Rect(40, 300, lips.width, lips.height)).convertTo(texture, CV_8UC3);
  texture.copyTo(covered(lips));
  const cv::Mat hidden = SmoothFloat(covered);
  // Twenty frames of the still mouth for the history, then the covered
  // frame with the corners' units off by 0.2: they would come back from
  // there; with the lips hidden they keep it.
  const auto corners_after = [&](bool lips_covered) {
    facetrack::MouthMatchHistory history;
    Eigen::VectorXd alpha = Animation({});
    for (int f = 0; f < 20; ++f) {
      facetrack::TrackMouth(mouth, Candide(), facetrack::test::Face().identity, neutral, kFrontal, kWeak,
                            Eigen::Vector2d::Zero(), 1.0, options, &alpha, &history);
    }
    alpha[mouth.au_stretch] = 0.2;
    alpha[mouth.au_depress] = 0.2;
    const facetrack::MouthResult result =
        facetrack::TrackMouth(mouth, Candide(), facetrack::test::Face().identity, lips_covered ? hidden : neutral,
                              kFrontal, kWeak, Eigen::Vector2d::Zero(), 1.0, options, &alpha, &history);
    INFO("lips' matches " << result.similarity[0] << ", " << result.similarity[1] << "; hidden above "
                          << history.HoldAbove(0) << ", " << history.HoldAbove(1));
    return Eigen::Vector2d(alpha[mouth.au_stretch], alpha[mouth.au_depress]);
  };
  const Eigen::Vector2d seen = corners_after(false), covered_lips = corners_after(true);
  INFO("corners' units: " << seen.transpose() << " with the lips in view, " << covered_lips.transpose() << " hidden");
  CHECK(seen.cwiseAbs().maxCoeff() < 0.05);
  CHECK(covered_lips.x() == Approx(0.2).margin(1e-9));
  CHECK(covered_lips.y() == Approx(0.2).margin(1e-9));
}

// The head moving up and down by 40 px over 16 frames, 15.7 px a frame at
// its fastest, in the first frame; the shutter open 0.6 of each frame (13
// views averaged); through `camera`. The mouth never moves.
constexpr double kShutter = 0.6;
std::vector<cv::Mat> BlurredBobbingHead(int frames, const facetrack::Camera& camera, double amplitude = 40.0) {
  std::vector<cv::Mat> out;
  for (int t = 0; t < frames; ++t) {
    cv::Mat sum = cv::Mat::zeros(480, 640, CV_32FC3);
    for (int k = 0; k <= 12; ++k) {
      const double time = t + kShutter * (k / 12.0 - 0.5);
      cv::Mat view;
      RenderAt(Pose(0.0, 0.0, 0.0, 130.0, 320.0, 240.0 + amplitude * std::sin(2.0 * M_PI * time / 16.0)), camera)
          .convertTo(view, CV_32FC3);
      sum += view / 13.0;
    }
    cv::Mat frame;
    sum.convertTo(frame, CV_8UC3);
    out.push_back(frame);
  }
  return out;
}

// The largest of the four mouth units in each of `frames`, tracked by
// `pipeline`; *adopted_at: the frame the views were adopted in (-1: none).
std::vector<double> WorstMouthUnits(facetrack::Pipeline* pipeline, const std::vector<cv::Mat>& frames,
                                    int* adopted_at = nullptr) {
  std::vector<double> worst;
  for (size_t f = 0; f < frames.size(); ++f) {
    const facetrack::FrameResult r = pipeline->Track(frames[f]);
    REQUIRE(r.has_pose());
    if (adopted_at != nullptr && r.views_adopted) *adopted_at = static_cast<int>(f);
    worst.push_back(LargestMouthUnit(pipeline->animation()));
  }
  return worst;
}

double MaxOf(const std::vector<double>& v, size_t from, size_t to) {
  return *std::max_element(v.begin() + static_cast<std::ptrdiff_t>(from), v.begin() + static_cast<std::ptrdiff_t>(to));
}

// The largest of `measure` (of the pipeline after each frame, and the
// frame's result) over `frames`, tracked through weak perspective with the
// options `change` makes: the placement without dlib, the same with and
// without it.
double WorstOver(const std::vector<cv::Mat>& frames, const std::function<void(facetrack::PipelineOptions*)>& change,
                 const std::function<double(const facetrack::Pipeline&, const facetrack::FrameResult&)>& measure) {
  facetrack::PipelineOptions options = facetrack::test::WeakOptions();
  options.init.use_landmarks = false;
  change(&options);
  facetrack::Pipeline pipeline(Candide(), options);
  std::string error;
  REQUIRE(pipeline.Init(&error));
  double worst = 0.0;
  for (const cv::Mat& frame : frames) {
    const facetrack::FrameResult r = pipeline.Track(frame);
    REQUIRE(r.has_pose());
    worst = std::max(worst, measure(pipeline, r));
  }
  return worst;
}

TEST_CASE("The pipeline keeps a still mouth still while the head moves fast and blurs", "[trackers][mouth][pipeline]") {
  const std::vector<cv::Mat> frames = BlurredBobbingHead(24, kWeak);
  const auto worst_unit = [&](double shutter) {
    return WorstOver(
        frames,
        [&](facetrack::PipelineOptions* o) {
          o->use_mouth = true;
          o->shutter = shutter;
        },
        [](const facetrack::Pipeline& p, const facetrack::FrameResult&) { return LargestMouthUnit(p.animation()); });
  };
  const double compensated = worst_unit(kShutter), ignored = worst_unit(0.0);
  // Measured: 0.05 compensated, 0.50 not.
  INFO("worst mouth unit over 24 frames: " << compensated << " compensated, " << ignored << " not");
  CHECK(compensated < 0.08);
  CHECK(ignored > 4.0 * compensated);
}

TEST_CASE("The brows' blur is the shutter's share of their motion, in rectified pixels", "[trackers][eyebrows]") {
  const facetrack::EyebrowModel brow =
      facetrack::MakeEyebrowModel(Candide(), Identity(), true, SmoothFloat(RenderAt(kFrontal)), kFrontal, kWeak,
                                  facetrack::EyebrowTrackerOptions());
  REQUIRE(brow.valid);
  // 10 px down in the image is 5 px of exposure at a shutter of 0.5, down the rows.
  const Pose down(0.0, 0.0, 0.0, 130.0, 320.0, 250.0);
  const Eigen::Vector2d blur = facetrack::EyebrowBlur(brow, Identity(), kFrontal, down, kWeak, 0.5);
  CHECK(std::abs(blur.x()) < 1e-6);
  CHECK(blur.y() == Approx(5.0 / (brow.region.step().y() * 130.0)).epsilon(1e-3));
  CHECK(facetrack::EyebrowBlur(brow, Identity(), kFrontal, down, kWeak, 0.0).norm() == 0.0);
}

TEST_CASE("The pipeline keeps still brows still while the head moves fast and blurs",
          "[trackers][eyebrows][pipeline]") {
  const std::vector<cv::Mat> frames = BlurredBobbingHead(24, kWeak, 60.0);
  const auto worst_unit = [&](double shutter) {
    return WorstOver(
        frames, [&](facetrack::PipelineOptions* o) { o->shutter = shutter; },
        [](const facetrack::Pipeline& p, const facetrack::FrameResult&) { return LargestBrowUnit(p.animation()); });
  };
  const double compensated = worst_unit(kShutter), ignored = worst_unit(0.0);
  // Measured: 0.006 compensated, 0.11 not (23.6 px a frame at the fastest).
  INFO("worst eyebrow unit over 24 frames: " << compensated << " compensated, " << ignored << " not");
  CHECK(compensated < 0.02);
  CHECK(ignored > 5.0 * compensated);
}

TEST_CASE("A template cut while the head moves fast keeps a still head's pitch where the frames are sharp",
          "[trackers][template][pipeline]") {
  // Placed at the bobbing head's fastest (23.6 px a frame: a template
  // smeared over 14 px); the head never turns.
  const std::vector<cv::Mat> frames = BlurredBobbingHead(24, kWeak, 60.0);
  const auto worst_pitch = [&](double min_template_blur_px) {
    return WorstOver(
               frames,
               [&](facetrack::PipelineOptions* o) {
                 o->shutter = kShutter;
                 o->min_template_blur_px = min_template_blur_px;
               },
               [](const facetrack::Pipeline&, const facetrack::FrameResult& r) { return std::abs(r.pose.rx()); }) /
           kDeg;
  };
  const double compensated = worst_pitch(4.0), ignored = worst_pitch(1e6);
  // Measured: 0.19 deg compensated, 0.99 not.
  INFO("worst pitch over 24 frames: " << compensated << " deg compensated, " << ignored << " deg not");
  CHECK(compensated < 0.4);
  CHECK(ignored > 2.5 * compensated);
}

TEST_CASE("The mouth cut again at the views' placement keeps the blur of the placement's frame",
          "[trackers][mouth][pipeline]") {
  if (!facetrack::LandmarkDetector::Available()) return;  // No views without the predictor.
  // The views correct the placement in frame 12, where the head stands
  // still at the top of its way; in the placement's frame it moves
  // fastest (23 px a frame). The mouth's templates are cut again in that
  // frame, and must be matched with its blur, not with frame 12's.
  const facetrack::Camera pinhole = facetrack::Camera::Pinhole(576.0, 576.0, 319.5, 239.5);
  const std::vector<cv::Mat> frames = BlurredBobbingHead(44, pinhole, 60.0);
  facetrack::PipelineOptions options;
  options.use_mouth = true;
  options.shutter = kShutter;
  options.views.views = 4;
  options.views.every = 4;
  options.camera.fx = options.camera.fy = 576.0;
  facetrack::Pipeline pipeline(Candide(), options);
  std::string error;
  REQUIRE(pipeline.Init(&error));
  int adopted_at = -1;
  const std::vector<double> worst = WorstMouthUnits(&pipeline, frames, &adopted_at);
  REQUIRE(adopted_at == 12);
  const double before = MaxOf(worst, 0, 12), after = MaxOf(worst, 13, worst.size());
  // Measured: 0.08 before, 0.10 after (0.36 after, the units held from
  // frame 15 on, with frame 12's blur; 0.21 and 0.21 before the head
  // template took the placement frame's blur into account).
  INFO("worst mouth unit: " << before << " in frames 0 to 11, " << after << " in 13 to 43");
  CHECK(after < 0.2);
}

TEST_CASE("The mouth's corner templates are cut on the landmarks' corners", "[trackers][mouth]") {
  // A stretched, open mouth tracked with the model placed as the landmark placement put takeo_mouth_still's
  // first frame: 1.75 degrees of roll, 1.7 and 1.8 px off (the pose is
  // held there, as the template tracker keeps it).
  const Pose placed(0.0, 0.0, -1.75 * kDeg, 129.7, 318.3, 238.2);
  const cv::Mat neutral = SmoothFloat(RenderAt(kFrontal));
  // The true corners, where a landmark detector finds them (iBUG 48, 54).
  const facetrack::PoseCamera<double> truth_view(kFrontal.data(), kWeak);
  std::vector<Eigen::Vector2d> landmarks(68, Eigen::Vector2d::Zero());
  landmarks[54] = truth_view.Project(Eigen::Vector3d(Identity().col(31)));
  landmarks[48] = truth_view.Project(Eigen::Vector3d(Identity().col(64)));
  const facetrack::MouthTrackerOptions options;
  const auto worst = [&](const std::vector<Eigen::Vector2d>& seen) {
    const facetrack::MouthModel mouth =
        facetrack::MakeMouthModel(Candide(), Identity(), neutral, placed, kWeak, options, seen);
    REQUIRE(mouth.valid);
    double worst_error = 0.0;
    for (double s : {0.3, -0.3, 0.0}) {
      const Eigen::VectorXd truth = Animation({{"lip_stretcher", s}, {"jaw_drop", 0.3}});
      const cv::Mat frame = SmoothFloat(RenderAt(kFrontal, kWeak, truth));
      Eigen::VectorXd alpha = Animation({});
      for (int f = 0; f < 8; ++f) {
        facetrack::TrackMouth(mouth, Candide(), facetrack::test::Face().identity, frame, placed, kWeak,
                              Eigen::Vector2d::Zero(), 1.0, options, &alpha);
      }
      worst_error = std::max(worst_error, std::abs(alpha[mouth.au_stretch] - s));
    }
    return worst_error;
  };
  // Landmarks further than the corners' search from the model's corners
  // (here 20 px below the truth) are not taken: Harris's corners then.
  std::vector<Eigen::Vector2d> far = landmarks;
  for (int i : {48, 54}) far[i] += Eigen::Vector2d(0.0, 20.0);
  const double on_landmarks = worst(landmarks), on_harris = worst({}), far_off = worst(far);
  INFO("worst stretcher error: " << on_landmarks << " on the landmarks, " << on_harris << " on Harris's corners, "
                                 << far_off << " with the landmarks far off");
  CHECK(on_landmarks < 0.06);
  CHECK(on_harris > 2.0 * on_landmarks);
  CHECK(far_off == Approx(on_harris));
}
