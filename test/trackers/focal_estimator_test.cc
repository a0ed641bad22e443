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

// Key frames of the neutral model seen through `truth` at poses turning by
// up to `turn_deg` on each axis, their points with Gaussian noise of
// noise_px and one point in ten thrown up to 15 px off (flow's outliers);
// the poses given to the estimate are the true ones perturbed, as a
// tracker under the wrong focal length would have them.
std::vector<FocalKeyFrame> NoisyKeyFrames(const Camera& truth, double turn_deg, double noise_px, uint32_t seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> noise(0.0, noise_px), perturb(0.0, 1.0);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  const Eigen::Matrix3Xd& shape = facetrack::test::Candide().vertices;
  std::vector<FocalKeyFrame> frames;
  for (int k = 0; k < 10; ++k) {
    const double a = 2.0 * 3.14159265358979323846 * k / 10.0;
    const Pose pose(turn_deg * kDeg * std::sin(a), turn_deg * kDeg * std::cos(a), 0.3 * turn_deg * kDeg * std::sin(2 * a),
                    130.0 + 5.0 * std::sin(a), 320.0 + 60.0 * std::cos(a), 240.0 + 30.0 * std::sin(a));
    const facetrack::PoseCamera<double> view(pose.data(), truth);
    const std::vector<bool> visible = facetrack::VisibleVertices(
        shape.cols(), facetrack::test::Candide().triangles,
        facetrack::FrontFacingTriangles(shape, facetrack::test::Candide().triangles, view.rotation, view.Viewer()));
    FocalKeyFrame frame;
    frame.pose = pose;
    for (int i = 0; i < 3; ++i) frame.pose.params[i] += perturb(rng) * kDeg;
    frame.pose.params[Pose::kTx] += 2.0 * perturb(rng);
    for (int i = 0; i < shape.cols(); ++i) {
      if (!visible[i]) continue;
      Eigen::Vector2d uv = view.Project(shape.col(i)) + Eigen::Vector2d(noise(rng), noise(rng));
      if (unit(rng) < 0.1) uv += Eigen::Vector2d(15.0 * (unit(rng) - 0.5), 15.0 * (unit(rng) - 0.5));
      frame.tracks.push_back(i);
      frame.points.push_back(shape.col(i));
      frame.observed_px.push_back(uv);
    }
    frames.push_back(frame);
  }
  return frames;
}

}  // namespace

TEST_CASE("The focal estimate recovers a known focal length from noisy tracks of a turning head",
          "[trackers][focal]") {
  const facetrack::FocalEstimatorOptions options;
  for (double widths : {0.6, 0.9, 1.4}) {
    const Camera truth = Camera::Pinhole(widths * 640.0, widths * 640.0, 319.5, 239.5);
    const Camera prior = Camera::Pinhole(640.0, 640.0, 319.5, 239.5);
    const facetrack::FocalEstimate e =
        facetrack::EstimateFocalLength(NoisyKeyFrames(truth, 25.0, 0.5, 3), prior, 640, options);
    INFO(widths << " widths: " << e.Describe());
    REQUIRE(e.solved);
    CHECK(e.trusted);
    CHECK(std::abs(e.fx / truth.fx - 1.0) < 0.05);
    // One pose per key frame comes back, for the pipeline to go on from.
    CHECK(e.poses.size() == 10);
  }
}

TEST_CASE("The focal estimate says when the head has not turned enough", "[trackers][focal]") {
  const facetrack::FocalEstimatorOptions options;
  const Camera truth = Camera::Pinhole(576.0, 576.0, 319.5, 239.5);
  const Camera prior = Camera::Pinhole(640.0, 640.0, 319.5, 239.5);
  // 5 degrees each way: a spread of 10, under the 15 the estimate waits for.
  const facetrack::FocalEstimate small = facetrack::EstimateFocalLength(NoisyKeyFrames(truth, 5.0, 0.5, 4), prior, 640, options);
  INFO(small.Describe());
  CHECK_FALSE(small.solved);
  CHECK_FALSE(small.trusted);
  CHECK(small.spread_deg < options.min_spread_deg);
  // Enough turn but points far noisier than flow's: solved, not trusted.
  const facetrack::FocalEstimate noisy =
      facetrack::EstimateFocalLength(NoisyKeyFrames(truth, 10.0, 6.0, 5), prior, 640, options);
  INFO(noisy.Describe());
  CHECK(noisy.solved);
  CHECK_FALSE(noisy.trusted);
  CHECK(noisy.relative_sd > options.max_relative_sd);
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
  // Measured: 1.63 deg with the estimate (356 px), 2.68 with the prior, and
  // 0.74 given the true focal length.
  CHECK(estimated.late_error_deg < 0.7 * prior.late_error_deg);
  CHECK(estimated.late_error_deg < 2.0);
}
