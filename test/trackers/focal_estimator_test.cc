#include <facetrack/test/catch.h>  // First: see the header.

#include <facetrack/trackers/focal_estimator.h>

#include <random>

#include <facetrack/core/frontal_raster.h>
#include <facetrack/trackers/pipeline.h>
#include <facetrack/test/trackers/render_helpers.h>

using facetrack::Camera;
using facetrack::FocalKeyFrame;
using facetrack::Pose;

namespace {

constexpr double kDeg = facetrack::kRadiansPerDegree;  // 10 * kDeg: ten degrees.

const Pose kStart(0.0, 0.0, 0.0, 130.0, 320.0, 240.0);  // The placement's frame: frontal.

// The rendered face's neutral shape, which its templates are cut on.
Eigen::Matrix3Xd FaceShape() {
  return facetrack::test::Candide().Deform(facetrack::test::Face().identity,
                                           Eigen::VectorXd::Zero(facetrack::test::Candide().animation_units.size()));
}

// Key frames of the rendered head seen through `truth`, the even ones
// through `even` where given, at poses turning by up to `turn_deg` on each
// axis; the poses given to the estimate are the true ones perturbed (1 deg,
// 2 px), as a tracker under the wrong focal length would have them.
std::vector<FocalKeyFrame> RenderedKeyFrames(const Camera& truth, double turn_deg, uint32_t seed,
                                             const Camera* even = nullptr) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> perturb(0.0, 1.0);
  std::vector<FocalKeyFrame> frames;
  for (int k = 0; k < 8; ++k) {
    const double a = 2.0 * 3.14159265358979323846 * k / 8.0;
    const Pose pose(turn_deg * kDeg * std::sin(a), turn_deg * kDeg * std::cos(a),
                    0.3 * turn_deg * kDeg * std::sin(2 * a), 130.0 + 5.0 * std::sin(a), 320.0 + 60.0 * std::cos(a),
                    240.0 + 30.0 * std::sin(a));
    FocalKeyFrame frame;
    frame.pose = pose;
    for (int i = 0; i < 3; ++i) frame.pose.params[i] += perturb(rng) * kDeg;
    frame.pose.params[Pose::kTx] += 2.0 * perturb(rng);
    frame.smooth = facetrack::test::SmoothFloat(facetrack::test::RenderAt(pose, even && k % 2 == 0 ? *even : truth));
    frames.push_back(frame);
  }
  return frames;
}

// The placement's template through a camera, cut from the frontal frame
// rendered through `truth`.
facetrack::TemplateThrough Cut(const Camera& truth) {
  const cv::Mat placed = facetrack::test::SmoothFloat(facetrack::test::RenderAt(kStart, truth));
  const Eigen::Matrix3Xd shape = FaceShape();
  return [placed, shape](const Camera& camera) {
    return facetrack::ExtractHeadTemplate(placed, shape, facetrack::test::Candide().triangles, kStart, camera, {});
  };
}

facetrack::FocalEstimate Estimate(const std::vector<FocalKeyFrame>& frames, const Camera& truth,
                                  const facetrack::FocalEstimatorOptions& options) {
  const Camera prior = Camera::Pinhole(640.0, 640.0, 319.5, 239.5);
  const Eigen::Matrix3Xd shape = FaceShape();
  return facetrack::EstimateFocalLength(frames, Cut(truth), shape, facetrack::test::Candide().triangles, prior, 640,
                                        facetrack::TemplateTrackerOptions(), options);
}

}  // namespace

TEST_CASE("The focal estimate recovers a known focal length from rendered views of a turning head",
          "[trackers][focal]") {
  const facetrack::FocalEstimatorOptions options;
  for (double widths : {0.6, 0.9, 1.4}) {
    const Camera truth = Camera::Pinhole(widths * 640.0, widths * 640.0, 319.5, 239.5);
    const facetrack::FocalEstimate e = Estimate(RenderedKeyFrames(truth, 20.0, 3), truth, options);
    INFO(widths << " widths: " << e.Describe());
    REQUIRE(e.solved);
    CHECK(e.trusted);
    // Measured: -5.5 %, -3.5 % and -2.9 %; the goal is 10 %.
    CHECK(std::abs(e.fx / truth.fx - 1.0) < 0.1);
    // One pose per key frame comes back, for the pipeline to go on from,
    // nearer the truth than the tracker's.
    REQUIRE(e.poses.size() == 8);
    CHECK(std::abs(e.poses[2].ry() - 0.0) < 0.5 * kDeg);
    if (widths == 0.9) {
      // The template's bound alone: the same views refused once their
      // error is above it (an expression's is 0.4, the next test).
      CHECK(e.zssd < 0.01);
      facetrack::FocalEstimatorOptions strict = options;
      strict.max_template_error = 0.5 * e.zssd;
      CHECK_FALSE(Estimate(RenderedKeyFrames(truth, 20.0, 3), truth, strict).trusted);
    }
  }
}

TEST_CASE("The focal estimate says when the head has not turned enough, or the views disagree", "[trackers][focal]") {
  const facetrack::FocalEstimatorOptions options;
  const Camera truth = Camera::Pinhole(576.0, 576.0, 319.5, 239.5);
  // 5 degrees each way: a spread of about 10, under the 20 the estimate waits for.
  const facetrack::FocalEstimate small = Estimate(RenderedKeyFrames(truth, 5.0, 4), truth, options);
  INFO(small.Describe());
  CHECK_FALSE(small.solved);
  CHECK_FALSE(small.trusted);
  CHECK(small.spread_deg < options.min_spread_deg);
  // Enough turn, but the even views through a lens of half the focal
  // length: the halves disagree, and the estimate is not used.
  const Camera wide = Camera::Pinhole(288.0, 288.0, 319.5, 239.5);
  const facetrack::FocalEstimate mixed = Estimate(RenderedKeyFrames(truth, 20.0, 5, &wide), truth, options);
  INFO(mixed.Describe());
  CHECK(mixed.solved);
  CHECK_FALSE(mixed.trusted);
  CHECK(mixed.disagreement > options.max_disagreement);
  // Enough turn through one lens, but a face the template does not show:
  // the mouth open and the brows raised in every view.
  Eigen::VectorXd alpha = Eigen::VectorXd::Zero(facetrack::test::Candide().animation_units.size());
  alpha[facetrack::test::Candide().FindAnimationUnit("jaw_drop")] = 0.8;
  alpha[facetrack::test::Candide().FindAnimationUnit("lip_stretcher")] = 0.6;
  for (const char* brow : {"raise_l_i_eyebrow", "raise_l_m_eyebrow", "raise_r_i_eyebrow", "raise_r_m_eyebrow"}) {
    alpha[facetrack::test::Candide().FindAnimationUnit(brow)] = 0.1;
  }
  std::vector<FocalKeyFrame> expressive = RenderedKeyFrames(truth, 20.0, 6);
  for (FocalKeyFrame& frame : expressive) {
    frame.smooth = facetrack::test::SmoothFloat(facetrack::test::RenderAt(frame.pose, truth, alpha));
  }
  const facetrack::FocalEstimate unlike = Estimate(expressive, truth, options);
  INFO(unlike.Describe());
  CHECK(unlike.solved);
  CHECK_FALSE(unlike.trusted);
  CHECK(unlike.zssd > options.max_template_error);
}

TEST_CASE("A frame is a key frame only when it has turned away from every key frame", "[trackers][focal]") {
  facetrack::FocalEstimatorOptions options;
  std::vector<FocalKeyFrame> frames(1);
  frames[0].pose = Pose(0.0, 0.0, 0.0, 130.0, 320.0, 240.0);
  CHECK_FALSE(facetrack::WantsKeyFrame(frames, Pose(0.0, 3 * kDeg, 0.0, 130.0, 320.0, 240.0), options));
  CHECK(facetrack::WantsKeyFrame(frames, Pose(0.0, 6 * kDeg, 0.0, 130.0, 300.0, 240.0), options));
  options.max_key_frames = 4;
  frames.resize(4);
  for (int k = 1; k < 4; ++k) frames[k].pose = Pose(k * 10 * kDeg, 0.0, 0.0, 130.0, 320.0, 240.0);
  CHECK_FALSE(facetrack::WantsKeyFrame(frames, Pose(0.0, 30 * kDeg, 0.0, 130.0, 320.0, 240.0), options));
  CHECK(facetrack::RotationSpreadDeg(frames) == Approx(30.0));
}

TEST_CASE("FocalEstimatorOptions::Check names the value refused", "[trackers][focal]") {
  facetrack::FocalEstimatorOptions options;
  std::string error;
  CHECK(options.Check(&error));
  options.max_key_frames = 2;
  CHECK_FALSE(options.Check(&error));
  CHECK(error.find("got 2") != std::string::npos);
  options = facetrack::FocalEstimatorOptions();
  options.min_widths = 5.0;
  CHECK_FALSE(options.Check(&error));
  CHECK(error.find("min_widths") != std::string::npos);
  options = facetrack::FocalEstimatorOptions();
  options.min_key_frames = 20;  // More than max_key_frames.
  CHECK_FALSE(options.Check(&error));
  CHECK(error.find("min_key_frames") != std::string::npos);
  options = facetrack::FocalEstimatorOptions();
  options.max_template_error = 0.0;
  CHECK_FALSE(options.Check(&error));
  CHECK(error.find("max_template_error") != std::string::npos);
  options = facetrack::FocalEstimatorOptions();
  options.placement_tilt_deg = -1.0;
  CHECK_FALSE(options.Check(&error));
  CHECK(error.find("placement_tilt_deg") != std::string::npos);
}

TEST_CASE("The pipeline finds a wide lens's focal length from a turning head and tracks on with it",
          "[trackers][focal][pipeline]") {
  // A 0.6-width lens (384 px at 640 px wide, the head 38 cm away at s = 130)
  // while the pipeline starts from its prior of one width (640 px).
  const Camera truth = Camera::Pinhole(384.0, 384.0, 319.5, 239.5);
  auto pose_at = [](int f) {
    return Pose(18 * kDeg * std::sin(2 * 3.14159265 * f / 70.0), 30 * kDeg * std::sin(2 * 3.14159265 * f / 50.0),
                0.0, 130.0, 320.0, 240.0);
  };
  // The worst angle error over frames 60-89, with or without the estimate.
  struct Run {
    double late_error_deg = 0.0;
    int updated_at = -1;
    double fx = 0.0;
    std::string estimate;
  };
  auto run = [&](bool estimate) {
    facetrack::PipelineOptions options;
    options.estimate_focal = estimate;
    facetrack::Pipeline pipeline(facetrack::test::Candide(), options);
    std::string error;
    REQUIRE(pipeline.Init(&error));
    pipeline.StartAt(pose_at(0));
    Run out;
    for (int f = 0; f < 90; ++f) {
      const facetrack::FrameResult r = pipeline.Track(facetrack::test::RenderAt(pose_at(f), truth));
      REQUIRE(r.has_pose());
      if (r.focal_updated && out.updated_at < 0) out.updated_at = f;
      for (int k = 0; k < 3 && f >= 60; ++k) {
        out.late_error_deg = std::max(out.late_error_deg, std::abs(r.pose.params[k] - pose_at(f).params[k]) / kDeg);
      }
    }
    out.fx = pipeline.camera().fx;
    out.estimate = pipeline.focal_estimate().Describe();
    return out;
  };
  const Run estimated = run(true), prior = run(false);
  INFO(estimated.estimate << "; first used at frame " << estimated.updated_at << "; worst angle error in frames "
                          << "60-89: " << estimated.late_error_deg << " deg, " << prior.late_error_deg
                          << " with the prior");
  CHECK(estimated.updated_at > 0);
  CHECK(std::abs(estimated.fx / truth.fx - 1.0) < 0.1);
  CHECK(prior.fx == 640.0);
  // Measured: 0.62 deg with the estimate (394 px, used from frame 9), 2.65
  // with the prior.
  CHECK(estimated.late_error_deg < 0.7 * prior.late_error_deg);
  CHECK(estimated.late_error_deg < 2.0);
}

TEST_CASE("Rewound after a trusted estimate, the pipeline tracks the first frames again through it",
          "[trackers][focal][pipeline]") {
  // The lens and the turning head of the test above.
  const Camera truth = Camera::Pinhole(384.0, 384.0, 319.5, 239.5);
  auto pose_at = [](int f) {
    return Pose(18 * kDeg * std::sin(2 * 3.14159265 * f / 70.0), 30 * kDeg * std::sin(2 * 3.14159265 * f / 50.0), 0.0,
                130.0, 320.0, 240.0);
  };
  facetrack::PipelineOptions options;
  options.estimate_focal = true;
  facetrack::Pipeline pipeline(facetrack::test::Candide(), options);
  std::string error;
  REQUIRE(pipeline.Init(&error));
  // Each frame's worst angle error in a pass, its first frame's number and
  // the frame an estimate was used in.
  struct Pass {
    std::vector<double> error_deg;
    int first_frame = 0;
    int updated_at = -1;
    double WorstBefore(int end) const {  // Over frames 3 .. end - 1.
      return *std::max_element(error_deg.begin() + 3, error_deg.begin() + end);
    }
  };
  auto pass = [&](int frames) {
    pipeline.StartAt(pose_at(0));
    Pass out;
    for (int f = 0; f < frames; ++f) {
      const facetrack::FrameResult r = pipeline.Track(facetrack::test::RenderAt(pose_at(f), truth));
      REQUIRE(r.has_pose());
      if (f == 0) out.first_frame = r.frame;
      if (r.focal_updated && out.updated_at < 0) out.updated_at = f;
      double worst = 0.0;
      for (int k = 0; k < 3; ++k) worst = std::max(worst, std::abs(r.pose.params[k] - pose_at(f).params[k]) / kDeg);
      out.error_deg.push_back(worst);
    }
    return out;
  };
  const Pass first = pass(40);
  REQUIRE(first.updated_at > 6);  // The frames before it had the prior's 640 px.
  const double estimate = pipeline.camera().fx;
  pipeline.Rewind();
  const Pass again = pass(first.updated_at);
  const double before = first.WorstBefore(first.updated_at), after = again.WorstBefore(first.updated_at);
  INFO(pipeline.focal_estimate().Describe()
       << "; estimated in frame " << first.updated_at << "; worst angle error in frames 3 to it: " << after
       << " deg tracked again, " << before << " first");
  CHECK(again.first_frame == 1);
  CHECK(again.updated_at < 0);  // Not estimated again: the estimate's focal length from the first frame.
  CHECK_FALSE(pipeline.estimates_focal());
  CHECK(pipeline.camera().fx == estimate);
  CHECK(pipeline.focal_estimate().trusted);
  // Measured: 0.42 deg tracked again through the estimate (394 px, from
  // frame 9), 1.84 the first time, through the prior.
  CHECK(after < 0.7 * before);
}

namespace {

// The placement's template through a camera at a placement, cut from the
// frame rendered at `shown` (the frontal kStart) through `truth`.
facetrack::TemplateAt CutAt(const Camera& truth, const Pose& shown = kStart,
                            const facetrack::HeadTemplateOptions& grid = facetrack::HeadTemplateOptions()) {
  const cv::Mat placed = facetrack::test::SmoothFloat(facetrack::test::RenderAt(shown, truth));
  const Eigen::Matrix3Xd shape = FaceShape();
  return [placed, shape, grid](const Camera& camera, const Pose& placement) {
    return facetrack::ExtractHeadTemplate(placed, shape, facetrack::test::Candide().triangles, placement, camera, grid);
  };
}

const Camera kPrior = Camera::Pinhole(640.0, 640.0, 319.5, 239.5);

// The placement *placed and the focal length refined together from the
// estimate `first` through the prior (RefinePlacementAndFocal, *placed
// moved).
facetrack::FocalEstimate Refine(const facetrack::FocalEstimate& first, const std::vector<FocalKeyFrame>& frames,
                                const facetrack::TemplateAt& cut_at, bool search_tilt, Pose* placed,
                                const facetrack::FocalEstimatorOptions& options) {
  return facetrack::RefinePlacementAndFocal(first, frames, cut_at, FaceShape(), facetrack::test::Candide().triangles,
                                            kPrior, 640, facetrack::TemplateTrackerOptions(), options, placed,
                                            search_tilt);
}

// The estimate through the prior (640 px) at the placement *placed, then
// Refine() from it: the two estimates.
std::pair<facetrack::FocalEstimate, facetrack::FocalEstimate> EstimateThenRefine(
    const std::vector<FocalKeyFrame>& frames, const facetrack::TemplateAt& cut_at, bool search_tilt, Pose* placed,
    const facetrack::FocalEstimatorOptions& options = facetrack::FocalEstimatorOptions()) {
  const Pose at = *placed;
  const facetrack::TemplateThrough cut = [&](const Camera& c) { return cut_at(c, at); };
  const facetrack::FocalEstimate first =
      facetrack::EstimateFocalLength(frames, cut, FaceShape(), facetrack::test::Candide().triangles, kPrior, 640,
                                     facetrack::TemplateTrackerOptions(), options);
  return {first, Refine(first, frames, cut_at, search_tilt, placed, options)};
}

}  // namespace

TEST_CASE("The turned views move a misplaced placement back onto the face", "[trackers][focal]") {
  const facetrack::FocalEstimatorOptions options;
  const Camera truth = Camera::Pinhole(576.0, 576.0, 319.5, 239.5);
  const std::vector<FocalKeyFrame> frames = RenderedKeyFrames(truth, 20.0, 7);
  const Eigen::Matrix3Xd shape = FaceShape();
  const auto& triangles = facetrack::test::Candide().triangles;
  // As the landmarks place a face: 4 % small, 2.5 and 2 px off, 1.5 deg rolled.
  Pose misplaced = kStart;
  misplaced.params[Pose::kScale] *= 0.96;
  misplaced.params[Pose::kTx] -= 2.5;
  misplaced.params[Pose::kTy] += 2.0;
  misplaced.params[Pose::kRz] += 1.5 * kDeg;
  const facetrack::PlacementRefinement r = facetrack::RefinePlacement(
      frames, CutAt(truth), shape, triangles, truth, misplaced, facetrack::TemplateTrackerOptions(), options);
  INFO("scale " << r.placement.scale() << " tx " << r.placement.tx() << " ty " << r.placement.ty() << " rz "
                << r.placement.rz() / kDeg << " error " << r.before << " -> " << r.after << " in " << r.evaluations);
  CHECK(r.after < 0.5 * r.before);
  CHECK(std::abs(r.placement.scale() / kStart.scale() - 1.0) < 0.01);
  CHECK(std::abs(r.placement.tx() - kStart.tx()) < 1.0);
  CHECK(std::abs(r.placement.ty() - kStart.ty()) < 1.0);
  CHECK(std::abs(r.placement.rz()) < 0.5 * kDeg);
  CHECK(r.placement.rx() == 0.0);  // The tilt is kept.
  CHECK(r.placement.ry() == 0.0);

  // With the focal length: the estimate at the misplaced model, then the
  // two refined together.
  Pose placed = misplaced;
  const auto [first, both] = EstimateThenRefine(frames, CutAt(truth), false, &placed);
  REQUIRE(first.trusted);
  INFO(first.Describe() << " | " << both.Describe());
  CHECK(both.trusted);
  CHECK(both.placement.refined);
  CHECK(std::abs(both.fx / truth.fx - 1.0) < std::abs(first.fx / truth.fx - 1.0));
  CHECK(std::abs(both.fx / truth.fx - 1.0) < 0.05);
  CHECK(std::abs(placed.rz()) < 0.5 * kDeg);
  CHECK(both.zssd < first.zssd);
}

TEST_CASE("A turned placement's misread tilt is found from the turned views", "[trackers][focal]") {
  const Camera truth = Camera::Pinhole(576.0, 576.0, 319.5, 239.5);
  // The head placed 10 degrees down and 20 to the side, the landmarks
  // reading that turn 6 and 8 degrees off (lenna_turned_start's first
  // placement: +5.9 and +7.9).
  const Pose shown(-10.0 * kDeg, 20.0 * kDeg, 0.0, 130.0, 320.0, 240.0);
  Pose misread = shown;
  misread.params[Pose::kRx] += 6.0 * kDeg;
  misread.params[Pose::kRy] += 8.0 * kDeg;
  // Key frames of the head turning back and across, as tracked from the
  // misread placement: each true rotation R seen as R * R_shown^T * R_misread.
  const Eigen::Matrix3d misread_from_shown = facetrack::RotationMatrix(shown.rx(), shown.ry(), shown.rz()).transpose() *
                                             facetrack::RotationMatrix(misread.rx(), misread.ry(), misread.rz());
  std::vector<FocalKeyFrame> frames;
  for (int k = 0; k < 8; ++k) {
    const double a = 2.0 * 3.14159265358979323846 * k / 8.0;
    const Pose pose((-5.0 + 10.0 * std::sin(a)) * kDeg, (5.0 + 20.0 * std::cos(a)) * kDeg, 0.0,
                    130.0 + 5.0 * std::sin(a), 320.0 + 40.0 * std::cos(a), 240.0 + 20.0 * std::sin(a));
    FocalKeyFrame frame;
    frame.smooth = facetrack::test::SmoothFloat(facetrack::test::RenderAt(pose, truth));
    const Eigen::Vector3d e = facetrack::EulerAnglesFromRotation(
        facetrack::RotationMatrix(pose.rx(), pose.ry(), pose.rz()) * misread_from_shown);
    frame.pose = Pose(e[0], e[1], e[2], pose.scale(), pose.tx(), pose.ty());
    frames.push_back(frame);
  }
  // The pipeline's search on a template of fewer points (a grid 14 px
  // apart, not 8): as precise here, in 0.8 s instead of 2.1 (and of 137
  // under the sanitizers).
  const facetrack::FocalEstimatorOptions options;
  facetrack::HeadTemplateOptions grid;
  grid.grid_step_px = 14;
  // Without the tilt searched the misread turn stays.
  const facetrack::TemplateAt cut_at = CutAt(truth, shown, grid);
  Pose kept = misread;
  const auto [first, frontal] = EstimateThenRefine(frames, cut_at, false, &kept, options);
  REQUIRE(first.solved);
  CHECK(kept.rx() == misread.rx());
  CHECK(kept.ry() == misread.ry());

  Pose placed = misread;
  const facetrack::FocalEstimate both = Refine(first, frames, cut_at, true, &placed, options);
  INFO(first.Describe() << " | " << frontal.Describe() << " | " << both.Describe() << " | placed rx "
                        << placed.rx() / kDeg << " ry " << placed.ry() / kDeg << " rz " << placed.rz() / kDeg);
  // Measured: the first estimate not trusted (template error 0.034); then
  // 585 px (0.001) at rx -9.75, ry 20.4, rz 0.5 deg (with the 8 px grid:
  // 602 px at -9.9, 20.1, 0.06).
  CHECK(both.trusted);
  CHECK(both.placement.refined);
  CHECK(both.zssd < first.zssd);
  CHECK(std::abs(placed.rx() - shown.rx()) < 1.5 * kDeg);
  CHECK(std::abs(placed.ry() - shown.ry()) < 1.5 * kDeg);
  CHECK(std::abs(placed.rz() - shown.rz()) < 1.0 * kDeg);
  CHECK(std::abs(both.fx / truth.fx - 1.0) < 0.1);
}
