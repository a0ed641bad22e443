#include <facetrack/test/catch.h>  // First: see the header.

#include <algorithm>
#include <cmath>
#include <memory>

#include <opencv2/video/tracking.hpp>

#include <facetrack/core/image_sampling.h>
#include <facetrack/test/trackers/render_helpers.h>
#include <facetrack/trackers/face_initializer.h>
#include <facetrack/trackers/optical_flow_tracker.h>
#include <facetrack/trackers/pipeline.h>
#include <facetrack/trackers/template_tracker.h>

using facetrack::Pose;
using facetrack::test::Candide;
using facetrack::test::Deg;
using facetrack::test::kWeak;

namespace {

constexpr double kDeg = facetrack::kRadiansPerDegree;  // 10 * kDeg: ten degrees.

Eigen::Matrix3Xd NeutralShape() {
  return Candide().Deform(facetrack::test::Face().identity, Eigen::VectorXd::Zero(Candide().animation_units.size()));
}

// The shape's vertices projected at pose (weak perspective), and which are visible there.
std::vector<Eigen::Vector2d> ProjectedVertices(const Eigen::Matrix3Xd& shape, const Pose& pose,
                                               std::vector<bool>* visible) {
  const facetrack::PoseCamera<double> view(pose.data(), kWeak);
  *visible = facetrack::VisibleVertices(
      shape.cols(), Candide().triangles,
      facetrack::FrontFacingTriangles(shape, Candide().triangles, view.rotation, view.Viewer()));
  std::vector<Eigen::Vector2d> points;
  for (int i = 0; i < shape.cols(); ++i) points.push_back(view.Project(shape.col(i)));
  return points;
}

// A frontal face rendered at 130 px a model unit, and its head template.
struct FrontalTemplate {
  const Pose pose{0.0, 0.0, 0.0, 130.0, 320.0, 240.0};
  const Eigen::Matrix3Xd shape = NeutralShape();
  const cv::Mat frame = facetrack::test::RenderAt(pose);
  const facetrack::HeadTemplate head =
      facetrack::ExtractHeadTemplate(facetrack::test::SmoothFloat(frame), shape, Candide().triangles, pose, kWeak, {});
};

}  // namespace

TEST_CASE("A template blurred along a line takes each point's mean along it in its frame", "[trackers][template]") {
  const FrontalTemplate t;
  const cv::Mat smooth = facetrack::test::SmoothFloat(t.frame);
  // Each point's own mean along 6 px to the right and left, sampled as the filter samples.
  const Eigen::Vector2d line(6.0, 0.0);
  const facetrack::HeadTemplate blurred = facetrack::BlurTemplate(t.head, smooth, line);
  REQUIRE(blurred.size() == t.head.size());
  REQUIRE(static_cast<int>(t.head.pixels.size()) == t.head.size());
  double worst = 0.0, moved = 0.0;
  for (int i = 0; i < t.head.size(); ++i) {
    double sum = 0.0;
    for (int k = 0; k <= 6; ++k) {
      const Eigen::Vector2d uv = t.head.pixels[i] + line * (k / 6.0 - 0.5);
      sum += facetrack::SampleBilinear(smooth, uv.x(), uv.y());
    }
    worst = std::max(worst, std::abs(blurred.intensities[i] - sum / 7.0));
    moved = std::max(moved, std::abs(blurred.intensities[i] - t.head.intensities[i]));
  }
  CHECK(worst < 1e-9);
  CHECK(moved > 5.0);  // Grey levels: the face's edges smear.
  double mean = 0.0;
  for (double v : blurred.intensities) mean += v / blurred.size();
  CHECK(blurred.mean == Approx(mean).epsilon(1e-12));
  // Under half a pixel: the template as it was.
  CHECK(facetrack::BlurTemplate(t.head, smooth, Eigen::Vector2d(0.3, 0.2)).intensities == t.head.intensities);
}

TEST_CASE("The head template weighs the points the expressions move, or leaves them out", "[trackers][template]") {
  const Pose pose(0.0, 0.0, 0.0, 130.0, 320.0, 240.0);
  const Eigen::Matrix3Xd shape = NeutralShape();
  const cv::Mat frame = facetrack::test::SmoothFloat(facetrack::test::RenderAt(pose));
  // The jaw drop's vertices, as the pipeline marks a tracked unit's.
  std::vector<bool> marked(Candide().NumVertices(), false);
  const int jaw = Candide().FindAnimationUnit("jaw_drop");
  REQUIRE(jaw >= 0);
  for (const auto& [vertex, delta] : Candide().animation_units[jaw].displacements) marked[vertex] = true;
  const auto on_marked = [&](const facetrack::SurfacePoint& p) {
    const Eigen::Vector3i& t = Candide().triangles[p.triangle];
    return marked[t[0]] || marked[t[1]] || marked[t[2]];
  };
  const facetrack::HeadTemplateOptions grid;
  const facetrack::HeadTemplate all =
      facetrack::ExtractHeadTemplate(frame, shape, Candide().triangles, pose, kWeak, grid, marked, 1.0);
  const facetrack::HeadTemplate half =
      facetrack::ExtractHeadTemplate(frame, shape, Candide().triangles, pose, kWeak, grid, marked, 0.5);
  const facetrack::HeadTemplate rigid =
      facetrack::ExtractHeadTemplate(frame, shape, Candide().triangles, pose, kWeak, grid, marked, 0.0);
  const int n_marked = static_cast<int>(std::count_if(all.points.begin(), all.points.end(), on_marked));
  CHECK(n_marked >= 10);
  REQUIRE(half.size() == all.size());
  CHECK(rigid.size() == all.size() - n_marked);
  for (int i = 0; i < half.size(); ++i) {
    CHECK(all.weights[i] == 1.0);
    CHECK(half.weights[i] == (on_marked(half.points[i]) ? 0.5 : 1.0));
  }
  for (const facetrack::SurfacePoint& p : rigid.points) CHECK_FALSE(on_marked(p));
}

TEST_CASE("Under a pinhole the placement puts the model's eyes on the detected ones", "[trackers][init]") {
  // Eq. 15-17 are weak perspective's; through a pinhole the eyes, behind
  // the model origin, project nearer the principal point (by 4 px here,
  // when the placement was weak perspective's).
  facetrack::FaceInitializer init;
  std::string error;
  REQUIRE(init.Load(facetrack::FaceInitializerOptions(), &error));
  const facetrack::Camera camera = facetrack::Camera::Pinhole(420.0, 420.0, 319.5, 239.5);
  const Pose truth(0.0, 0.0, 4 * kDeg, 130.0, 330.0, 245.0);
  const auto found = init.Detect(facetrack::test::Gray(facetrack::test::RenderAt(truth, camera)), Candide(), camera);
  REQUIRE(found.has_value());
  const facetrack::PoseCamera<double> view(found->pose.data(), camera);
  auto eye = [](int a, int b) {
    return Eigen::Vector3d(0.5 * (Candide().vertices.col(a) + Candide().vertices.col(b)));
  };
  const Eigen::Vector2d right = view.Project(eye(53, 56)), left = view.Project(eye(23, 20));
  INFO("right eye " << right.transpose() << " detected " << found->right_eye << "; left " << left.transpose()
                    << " detected " << found->left_eye);
  CHECK((right - Eigen::Vector2d(found->right_eye.x, found->right_eye.y)).norm() +
            (left - Eigen::Vector2d(found->left_eye.x, found->left_eye.y)).norm() <
        0.05);
  CHECK(std::abs(found->pose.tx() - truth.tx()) < 8.0);
}

TEST_CASE("The initialiser places the model on a rendered frontal face", "[trackers][init]") {
  facetrack::FaceInitializer init;
  std::string error;
  REQUIRE(init.Load(facetrack::FaceInitializerOptions(), &error));
  const Pose truth(0.0, 0.0, 4 * kDeg, 130.0, 330.0, 245.0);
  const auto found = init.Detect(facetrack::test::Gray(facetrack::test::RenderAt(truth)), Candide(), kWeak);
  REQUIRE(found.has_value());
  // The eye detector's boxes place the eyes within a few pixels: about 6 %
  // in scale, 2 degrees of roll and 8 px.
  CHECK(found->pose.scale() == Approx(truth.scale()).epsilon(0.08));
  CHECK(std::abs(Deg(found->pose.rz() - truth.rz())) < 2.5);
  CHECK(std::abs(found->pose.tx() - truth.tx()) < 8.0);
  CHECK(std::abs(found->pose.ty() - truth.ty()) < 8.0);
  // The lip line found near the model's (-0.461 at the rendered mouth shape).
  CHECK(std::abs(found->mouth_model_y - (-0.461 + 0.1 * facetrack::test::Face().identity[10])) < 0.06);
  // No face: nothing, not a guess.
  cv::Mat empty;
  facetrack::test::Face().background.convertTo(empty, CV_8UC3);
  CHECK_FALSE(init.Detect(facetrack::test::Gray(empty), Candide(), kWeak).has_value());
}

TEST_CASE("A given placement locates the lip line (eq. 18) of parted lips", "[trackers][init]") {
  facetrack::FaceInitializer init;
  std::string error;
  REQUIRE(init.Load(facetrack::FaceInitializerOptions(), &error));
  const Pose truth(0.0, 0.0, 0.0, 130.0, 320.0, 240.0);
  const facetrack::FaceInitialization placed =
      init.PlaceAt(facetrack::test::Gray(facetrack::test::RenderAt(truth)), kWeak, truth);
  CHECK(placed.pose.params == truth.params);
  // Where the rendered model's lips meet (its mouth shape unit moves them 0.1
  // model units a step), in pixels at this scale. Takeo's lips are parted on
  // the photo, the teeth showing, and the fit to his landmarks put the seam
  // at the lower lip's upper edge, below the teeth. The upper lip's lower
  // edge lies 3 px above it, the darkest row 5 px.
  const double rendered_y = -0.461 + 0.1 * facetrack::test::Face().identity[10];
  const double error_px = (placed.mouth_model_y - rendered_y) * truth.scale();
  INFO("lip line " << placed.mouth_model_y << " against " << rendered_y << ": " << error_px << " px");
  CHECK(std::abs(error_px) < 1.0);
}

TEST_CASE("The lip line of closed lips is the upper lip's lower edge, of parted lips the lower lip's upper edge",
          "[trackers][init]") {
  facetrack::FaceInitializer init;
  std::string error;
  REQUIRE(init.Load(facetrack::FaceInitializerOptions(), &error));
  // Horizontal bands of grey, (lower model y, grey) from the top; at 400 px a
  // model unit the profile's step of 0.005 is 2 px.
  const Pose pose(0.0, 0.0, 0.0, 400.0, 320.0, 60.0);
  const auto place = [&](const std::vector<std::pair<double, int>>& bands) {
    cv::Mat gray(480, 640, CV_8UC1, cv::Scalar(bands.back().second));
    int row = 0;
    for (const auto& [y, grey] : bands) {
      const int end = std::min(480, static_cast<int>(std::lround(pose.ty() - pose.scale() * y)));
      gray.rowRange(row, end).setTo(grey);
      row = end;
    }
    cv::GaussianBlur(gray, gray, cv::Size(0, 0), 1.5);
    return init.PlaceAt(gray, kWeak, pose).mouth_model_y;
  };
  // Closed (as Lenna): skin, the upper lip, the lower lip's highlight, its
  // shaded lower half, skin. The line: the upper lip's lower edge.
  CHECK(place({{-0.40, 180}, {-0.425, 110}, {-0.46, 170}, {-0.50, 135}, {-0.7, 160}}) == Approx(-0.425).margin(0.004));
  // Parted (as Takeo): the teeth between the upper lip and a dark line on
  // the lower lip's inner edge. The line: below the teeth.
  CHECK(place({{-0.40, 120}, {-0.425, 67}, {-0.455, 113}, {-0.47, 88}, {-0.51, 124}, {-0.7, 86}}) ==
        Approx(-0.455).margin(0.004));
  // The same band with a dark line too faint to be the lower lip's edge
  // (a fifth of the upper edge's contrast): closed.
  CHECK(place({{-0.40, 120}, {-0.425, 67}, {-0.455, 113}, {-0.47, 104}, {-0.51, 124}, {-0.7, 86}}) ==
        Approx(-0.425).margin(0.004));
  // A frame blurred by fast motion (as lenna_vertical_fast's first): 7 grey
  // levels of upper edge in a profile of 35, and a ripple below of half of
  // them: closed.
  CHECK(place({{-0.40, 172}, {-0.425, 137}, {-0.465, 144}, {-0.49, 140}, {-0.51, 145}, {-0.7, 160}}) ==
        Approx(-0.425).margin(0.004));
}

TEST_CASE("A re-detection searches the known size, and every size on its n-th try", "[trackers][init]") {
  facetrack::FaceInitializer init;
  std::string error;
  REQUIRE(init.Load(facetrack::FaceInitializerOptions(), &error));
  const Pose truth(0.0, 0.0, 0.0, 130.0, 330.0, 245.0);
  const cv::Mat gray = facetrack::test::Gray(facetrack::test::RenderAt(truth));
  const auto first = init.Detect(gray, Candide(), kWeak);
  REQUIRE(first.has_value());
  const double size = first->face.width;
  // Last seen in the far corner at this size: the region misses it, the
  // whole frame at the known size finds it.
  const cv::Rect corner(0, 0, static_cast<int>(size), static_cast<int>(size));
  const auto moved = init.Detect(gray, Candide(), kWeak, corner, size, 0);
  REQUIRE(moved.has_value());
  CHECK(moved->pose.scale() == Approx(first->pose.scale()).epsilon(0.05));
  CHECK(std::abs(moved->pose.tx() - first->pose.tx()) < 5.0);
  // Expected at a third of its size: outside the known sizes (1/1.6 to 1.6
  // times), found only by the search at every size: not on the 15th try,
  // which searches the faces below 80 px, but on the 16th, the larger ones.
  const int every_n = facetrack::FaceInitializerOptions().redetect_full_search_every;
  REQUIRE(size > facetrack::FaceInitializerOptions().redetect_split_face_px);
  CHECK_FALSE(init.Detect(gray, Candide(), kWeak, corner, size / 3.0, 0).has_value());
  CHECK_FALSE(init.Detect(gray, Candide(), kWeak, corner, size / 3.0, every_n - 2).has_value());
  CHECK_FALSE(init.Detect(gray, Candide(), kWeak, corner, size / 3.0, every_n - 1).has_value());
  const auto every = init.Detect(gray, Candide(), kWeak, corner, size / 3.0, every_n);
  REQUIRE(every.has_value());
  CHECK(every->pose.scale() == Approx(first->pose.scale()).epsilon(0.02));
  // With seen_face that try finds the face but leaves its eyes to the next,
  // which searches there at that size.
  cv::Rect seen;
  CHECK_FALSE(init.Detect(gray, Candide(), kWeak, corner, size / 3.0, every_n, &seen).has_value());
  REQUIRE(!seen.empty());
  CHECK(std::abs(seen.width - size) < 0.2 * size);
  const cv::Rect around(seen.x - seen.width / 2, seen.y - seen.height / 2, seen.width * 2, seen.height * 2);
  const auto verified = init.Detect(gray, Candide(), kWeak, around, seen.width, every_n + 1, &seen, true);
  REQUIRE(verified.has_value());
  CHECK(std::abs(verified->pose.tx() - first->pose.tx()) < 5.0);
  CHECK(seen.empty());
  // Bad options are named.
  facetrack::FaceInitializerOptions options;
  options.redetect_full_search_every = 0;
  CHECK_FALSE(options.Check(&error));
  CHECK(error.find("redetect_full_search_every") != std::string::npos);
}

TEST_CASE("A re-detection finds the face with its own cascade", "[trackers][init]") {
  const Pose truth(0.0, 0.0, 0.0, 130.0, 330.0, 245.0);
  const cv::Mat gray = facetrack::test::Gray(facetrack::test::RenderAt(truth));
  // The default (the LBP frontal face) finds it again where it was; a
  // cascade trained on cutlery does not, though the first detection, with
  // the Haar cascades, still does.
  for (const bool cutlery : {false, true}) {
    facetrack::FaceInitializerOptions options;
    if (cutlery) options.redetect_face_cascade = "../lbpcascades/lbpcascade_silverware.xml";
    facetrack::FaceInitializer init;
    std::string error;
    REQUIRE(init.Load(options, &error));
    const auto first = init.Detect(gray, Candide(), kWeak);
    REQUIRE(first.has_value());
    // Around the last face at twice its size, as the Pipeline asks.
    const cv::Rect& f = first->face;
    const auto again = init.Detect(
        gray, Candide(), kWeak, cv::Rect(f.x - f.width / 2, f.y - f.height / 2, 2 * f.width, 2 * f.height), f.width, 0);
    INFO("cutlery cascade " << cutlery);
    CHECK(again.has_value() == !cutlery);
    if (again) CHECK(again->pose.scale() == Approx(first->pose.scale()).epsilon(0.03));
  }
}

TEST_CASE("The initialiser names a cascade it cannot load", "[trackers][init]") {
  facetrack::FaceInitializer init;
  facetrack::FaceInitializerOptions options;
  options.face_cascades = {"/nonexistent/face.xml"};
  std::string error;
  CHECK_FALSE(init.Load(options, &error));
  CHECK(error.find("/nonexistent/face.xml") != std::string::npos);
  // The re-detection's cascade, by default a path relative to cascade_dir.
  facetrack::FaceInitializerOptions relative;
  relative.redetect_face_cascade = "../lbpcascades/missing_face.xml";
  CHECK_FALSE(init.Load(relative, &error));
  CHECK(error ==
        "/usr/share/opencv4/lbpcascades/missing_face.xml: cannot load the Viola-Jones cascade (Debian package "
        "opencv-data)");
  CHECK(init.Load(facetrack::FaceInitializerOptions(), &error));
}

TEST_CASE("The optical-flow stage recovers a known motion between rendered frames", "[trackers][flow]") {
  const Pose from(0.0, 0.0, 0.0, 130.0, 320.0, 240.0);
  const Pose to(2 * kDeg, 4 * kDeg, -2 * kDeg, 132.0, 327.0, 236.0);
  const cv::Mat a = facetrack::test::Gray(facetrack::test::RenderAt(from));
  const cv::Mat b = facetrack::test::Gray(facetrack::test::RenderAt(to));
  facetrack::OpticalFlowOptions options;
  std::vector<cv::Mat> pa, pb;
  cv::buildOpticalFlowPyramid(a, pa, cv::Size(options.window_px, options.window_px), options.pyramid_levels);
  cv::buildOpticalFlowPyramid(b, pb, cv::Size(options.window_px, options.window_px), options.pyramid_levels);
  const Eigen::Matrix3Xd shape = NeutralShape();
  std::vector<bool> visible;
  const std::vector<Eigen::Vector2d> points = ProjectedVertices(shape, from, &visible);
  auto track = [&](facetrack::RegistrationResidual residual) {
    options.residual = residual;
    return facetrack::TrackOpticalFlow(pa, pb, points, visible, std::vector<bool>(shape.cols(), false), shape, from,
                                       kWeak, options);
  };
  auto rotation_error = [&](const facetrack::OpticalFlowResult& r) {
    double e = 0.0;
    for (int k = 0; k < 3; ++k) e = std::max(e, std::abs(Deg(r.pose.params[k] - to.params[k])));
    return e;
  };
  const facetrack::OpticalFlowResult summed = track(facetrack::RegistrationResidual::kSummedDistance);
  for (auto loss : {facetrack::RobustLoss::Kind::kNone, facetrack::RobustLoss::Kind::kCauchy,
                    facetrack::RobustLoss::Kind::kGemanMcClure}) {
    options.loss.kind = loss;
    const facetrack::OpticalFlowResult r = track(facetrack::RegistrationResidual::kPerPoint);
    INFO("per-point loss " << static_cast<int>(loss));
    REQUIRE(r.ok);
    CHECK(r.points_used > 60);
    CHECK(rotation_error(r) < 0.5);
    CHECK(std::abs(r.pose.scale() - to.scale()) < 1.0);
    CHECK(std::abs(r.pose.tx() - to.tx()) < 0.5);
    CHECK(std::abs(r.pose.ty() - to.ty()) < 0.5);
    CHECK(r.summary.iterations <= 10);
    // The thesis's summed distance (eq. 20) is one residual: Levenberg-Marquardt
    // sees a rank-one J^T J and stops far off (docs/solver_benchmark.md).
    CHECK(rotation_error(summed) > rotation_error(r));
  }
  REQUIRE(summed.ok);
  CHECK(summed.summary.final_cost < summed.summary.initial_cost);
}

TEST_CASE("Lucas-Kanade on pyramids of two regions of their frames finds what whole-frame pyramids find",
          "[trackers][flow]") {
  const Pose from(0.0, 0.0, 0.0, 130.0, 320.0, 240.0);
  const Pose to(1 * kDeg, 3 * kDeg, -1 * kDeg, 131.0, 330.0, 232.0);
  const cv::Mat a = facetrack::test::Gray(facetrack::test::RenderAt(from));
  const cv::Mat b = facetrack::test::Gray(facetrack::test::RenderAt(to));
  facetrack::OpticalFlowOptions options;
  const cv::Size window(options.window_px, options.window_px);
  // The regions of the pipeline: of one size, corners on multiples of 8,
  // each around its frame's face.
  const cv::Rect ra(136, 40, 368, 400), rb(144, 32, 368, 400);
  std::vector<cv::Mat> whole_a, whole_b, part_a, part_b;
  cv::buildOpticalFlowPyramid(a, whole_a, window, options.pyramid_levels);
  cv::buildOpticalFlowPyramid(b, whole_b, window, options.pyramid_levels);
  cv::buildOpticalFlowPyramid(a(ra), part_a, window, options.pyramid_levels, true, cv::BORDER_REFLECT_101,
                              cv::BORDER_CONSTANT, false);
  cv::buildOpticalFlowPyramid(b(rb), part_b, window, options.pyramid_levels, true, cv::BORDER_REFLECT_101,
                              cv::BORDER_CONSTANT, false);
  const Eigen::Matrix3Xd shape = NeutralShape();
  std::vector<bool> visible;
  const std::vector<Eigen::Vector2d> points = ProjectedVertices(shape, from, &visible);
  const std::vector<bool> none(shape.cols(), false);
  const facetrack::OpticalFlowResult whole =
      facetrack::TrackOpticalFlow(whole_a, whole_b, points, visible, none, shape, from, kWeak, options);
  const facetrack::OpticalFlowResult part =
      facetrack::TrackOpticalFlow(part_a, part_b, points, visible, none, shape, from, kWeak, options, ra.tl(), rb.tl());
  REQUIRE(whole.ok);
  REQUIRE(part.ok);
  int compared = 0;
  double worst_px = 0.0;
  for (int i = 0; i < shape.cols(); ++i) {
    if (!whole.tracked_ok[i] || !part.tracked_ok[i]) continue;
    ++compared;
    worst_px = std::max(worst_px, (whole.tracked[i] - part.tracked[i]).norm());
  }
  CHECK(compared > 60);
  CHECK(worst_px < 0.05);  // Frame pixels, not region pixels: the origins are applied both ways.
  for (int k = 0; k < 6; ++k) CHECK(std::abs(whole.pose.params[k] - part.pose.params[k]) < 1e-2);
}

TEST_CASE("eq. 23 marks the distances far from the median as outliers", "[trackers][flow]") {
  std::vector<double> d(50);
  for (int i = 0; i < 50; ++i) d[i] = 0.5 + 0.01 * i;
  d[7] = 9.0;
  d[31] = 12.0;
  const std::vector<bool> out = facetrack::DistanceOutliers(d, std::vector<bool>(50, true), 2.0);
  CHECK(out[7]);
  CHECK(out[31]);
  CHECK(std::count(out.begin(), out.end(), true) == 2);
}

TEST_CASE("A turned head shows the template's points on its far side edge-on", "[trackers][template]") {
  const FrontalTemplate t;
  auto grazing_sides = [&](double yaw_deg, int* near_side, int* far_side) {
    const Pose turned(0.0, yaw_deg * facetrack::kRadiansPerDegree, 0.0, 130.0, 320.0, 240.0);
    const std::vector<bool> g = facetrack::GrazingPoints(t.head, t.shape, Candide().triangles, turned, kWeak, 0.3);
    *near_side = *far_side = 0;
    for (int i = 0; i < t.head.size(); ++i) {
      if (!g[i]) continue;
      // Counted by the face's side (model x) against the turn's sign.
      const double x = t.head.points[i].On(t.shape, Candide().triangles).x();
      ++(x * yaw_deg > 0.0 ? *near_side : *far_side);
    }
  };
  int near_side = 0, far_side = 0;
  grazing_sides(0.0, &near_side, &far_side);
  INFO("frontal: " << near_side + far_side << " of " << t.head.size());
  CHECK(near_side + far_side < t.head.size() / 20);
  for (double yaw : {-50.0, 50.0}) {
    grazing_sides(yaw, &near_side, &far_side);
    INFO("yaw " << yaw << ": " << near_side << " and " << far_side << " of " << t.head.size());
    // Many points, nearly all on one side: the side the turn takes away.
    CHECK(near_side + far_side > t.head.size() / 10);
    CHECK(std::min(near_side, far_side) * 10 < std::max(near_side, far_side));
  }
}

TEST_CASE("The template stage recovers a perturbed pose on a rendered frame", "[trackers][template]") {
  const Pose truth(3 * kDeg, -5 * kDeg, 2 * kDeg, 131.0, 323.0, 238.0);
  const Pose start(0.0, 0.0, 0.0, 130.0, 320.0, 240.0);  // Where the template was taken.
  const Eigen::Matrix3Xd shape = NeutralShape();
  const facetrack::HeadTemplateOptions grid;
  const facetrack::HeadTemplate head = facetrack::ExtractHeadTemplate(
      facetrack::test::SmoothFloat(facetrack::test::RenderAt(start)), shape, Candide().triangles, start, kWeak, grid);
  CHECK(head.size() > 250);
  CHECK(head.size() < 700);
  facetrack::TemplateTrackerOptions options;
  const facetrack::TemplateResult r =
      facetrack::RefinePose(facetrack::test::SmoothFloat(facetrack::test::RenderAt(truth)), head,
                            facetrack::TemplatePoints(head, shape, Candide().triangles),
                            facetrack::InitialTemplateState(head), start, kWeak, options);
  REQUIRE(r.summary.usable);
  for (int k = 0; k < 3; ++k) CHECK(std::abs(Deg(r.pose.params[k] - truth.params[k])) < 0.5);
  CHECK(std::abs(r.pose.scale() - truth.scale()) < 1.0);
  CHECK(std::abs(r.pose.tx() - truth.tx()) < 0.5);
  CHECK(std::abs(r.pose.ty() - truth.ty()) < 0.5);
  CHECK(r.zssd < 0.2);
  CHECK(r.summary.iterations <= 10);
}

TEST_CASE("Through a pinhole camera the template stage needs the camera's focal length", "[trackers][template]") {
  // A head 5 model units from a 650 px camera, turned 25 degrees: weak
  // perspective cannot explain its foreshortening, the pinhole model can.
  const facetrack::Camera kFocal = facetrack::Camera::Pinhole(650.0, 650.0, 319.5, 239.5);
  const Pose start(0.0, 0.0, 0.0, 130.0, 320.0, 240.0);
  const Pose truth(-8 * kDeg, 25 * kDeg, 5 * kDeg, 131.0, 324.0, 238.0);
  const Eigen::Matrix3Xd shape = NeutralShape();
  double error_deg[2];
  for (int use_focal = 0; use_focal < 2; ++use_focal) {
    const facetrack::Camera focal = use_focal ? kFocal : kWeak;
    const facetrack::HeadTemplate head =
        facetrack::ExtractHeadTemplate(facetrack::test::SmoothFloat(facetrack::test::RenderAt(start, kFocal)), shape,
                                       Candide().triangles, start, focal, {});
    // Started 3 degrees and 2 px from the truth, as after the optical flow.
    const Pose near(truth.rx() + 3 * kDeg, truth.ry() - 3 * kDeg, truth.rz(), 130.0, 322.0, 240.0);
    const facetrack::TemplateResult r =
        facetrack::RefinePose(facetrack::test::SmoothFloat(facetrack::test::RenderAt(truth, kFocal)), head,
                              facetrack::TemplatePoints(head, shape, Candide().triangles),
                              facetrack::InitialTemplateState(head), near, focal, facetrack::TemplateTrackerOptions());
    error_deg[use_focal] = 0.0;
    for (int k = 0; k < 3; ++k)
      error_deg[use_focal] = std::max(error_deg[use_focal], std::abs(Deg(r.pose.params[k] - truth.params[k])));
  }
  INFO("weak perspective " << error_deg[0] << " deg, pinhole " << error_deg[1] << " deg");
  CHECK(error_deg[1] < 0.5);
  CHECK(error_deg[1] < error_deg[0]);
}

TEST_CASE("Template outliers (eq. 33) gather on an occluded patch", "[trackers][template]") {
  const auto& [pose, shape, frame, head] = FrontalTemplate();
  cv::Mat occluded = frame.clone();
  const cv::Rect patch(330, 200, 60, 60);  // Over the subject's left eye.
  occluded(patch).setTo(cv::Scalar(10, 10, 10));
  const std::vector<Eigen::Vector3d> points = facetrack::TemplatePoints(head, shape, Candide().triangles);
  const facetrack::TemplateResult r =
      facetrack::RefinePose(facetrack::test::SmoothFloat(occluded), head, points, facetrack::InitialTemplateState(head),
                            pose, kWeak, facetrack::TemplateTrackerOptions());
  int in_patch = 0, in_patch_outliers = 0, outside_outliers = 0;
  const facetrack::PoseCamera<double> view(pose.data(), kWeak);
  for (int i = 0; i < head.size(); ++i) {
    const Eigen::Vector2d uv = view.Project(points[i]);
    if (patch.contains(cv::Point(cvRound(uv.x()), cvRound(uv.y())))) {
      ++in_patch;
      in_patch_outliers += r.next.outliers[i];
    } else {
      outside_outliers += r.next.outliers[i];
    }
  }
  REQUIRE(in_patch > 10);
  // The thesis's threshold (one sigma of the squared residuals, which the
  // occluded points themselves inflate) catches the patch where it differs
  // from the face (not where black covers the dark eye and brow) and nothing else.
  CHECK(in_patch_outliers > 0.5 * in_patch);
  CHECK(outside_outliers < 0.05 * (head.size() - in_patch));
}

TEST_CASE("On a low-contrast face an occluder lifts eq. 26's error but not the error over the face's points",
          "[trackers][template]") {
  // A grey, soft face (its intensities a quarter of the rendered spread
  // about their mean, as an old photograph's) and a bright textured patch
  // over its subject's right cheek and eye, about a fifth of the points.
  const FrontalTemplate frontal;
  cv::Mat faint;
  frontal.frame.convertTo(faint, -1, 0.25, 0.75 * 128.0);
  const facetrack::HeadTemplate head = facetrack::ExtractHeadTemplate(
      facetrack::test::SmoothFloat(faint), frontal.shape, Candide().triangles, frontal.pose, kWeak, {});
  const cv::Rect patch(245, 200, 70, 90);
  const std::vector<Eigen::Vector3d> points = facetrack::TemplatePoints(head, frontal.shape, Candide().triangles);
  const facetrack::PoseCamera<double> view(frontal.pose.data(), kWeak);
  int in_patch = 0;
  for (const Eigen::Vector3d& p : points) {
    const Eigen::Vector2d uv = view.Project(p);
    in_patch += patch.contains(cv::Point(cvRound(uv.x()), cvRound(uv.y())));
  }
  INFO(in_patch << " of " << head.size() << " points under the patch");
  REQUIRE(in_patch > 0.1 * head.size());
  REQUIRE(in_patch < 0.3 * head.size());
  auto refine = [&](int level, double normalization_mads) {
    cv::Mat occluded = faint.clone();
    cv::randu(occluded(patch), cv::Scalar::all(level - 20), cv::Scalar::all(level + 20));
    facetrack::TemplateTrackerOptions options;
    options.normalization_mads = normalization_mads;
    return facetrack::RefinePose(facetrack::test::SmoothFloat(occluded), head, points,
                                 facetrack::InitialTemplateState(head), frontal.pose, kWeak, options);
  };
  auto error_deg = [&](const Pose& p) {
    return std::max({std::abs(Deg(p.rx())), std::abs(Deg(p.ry())), std::abs(Deg(p.rz()))});
  };
  SECTION("the error over the face's points leaves the patch out") {
    cv::Mat occluded = faint.clone();
    cv::randu(occluded(patch), cv::Scalar::all(155), cv::Scalar::all(195));
    const cv::Mat image = facetrack::test::SmoothFloat(occluded);
    const facetrack::TemplateTrackState state = facetrack::InitialTemplateState(head);
    const facetrack::TemplateTrackerOptions options;
    const facetrack::TemplateResult r = facetrack::RefinePose(image, head, points, state, frontal.pose, kWeak, options);
    const double face_zssd = facetrack::FaceZssd(image, head, points, state, r, kWeak, options);
    INFO("eq. 26 " << r.zssd << ", over the face's points " << face_zssd);
    REQUIRE(r.summary.usable);
    CHECK(r.zssd > 0.6);  // PipelineOptions::max_template_error: lost by eq. 26.
    CHECK(face_zssd < 0.2);
    facetrack::TemplateTrackerOptions every_point = options;
    every_point.face_mads = 0.0;
    CHECK(facetrack::FaceZssd(image, head, points, state, r, kWeak, every_point) == r.zssd);
  }
  SECTION("the start normalisation over the face's points keeps the pose the patch's contrast pulls") {
    // The patch 2.5 of the face's standard deviations brighter than it.
    const facetrack::TemplateResult face = refine(150, 5.0);
    const facetrack::TemplateResult every = refine(150, 0.0);
    INFO("pose error over the face's points "
         << error_deg(face.pose) << " deg, " << std::abs(face.pose.tx() - frontal.pose.tx()) << " px; over every point "
         << error_deg(every.pose) << " deg, " << std::abs(every.pose.tx() - frontal.pose.tx()) << " px");
    CHECK(error_deg(face.pose) < 0.5);
    CHECK(std::abs(face.pose.tx() - frontal.pose.tx()) < 0.5);
    CHECK(error_deg(every.pose) > 2.0 * error_deg(face.pose));
  }
}

TEST_CASE("The template's robust loss keeps the pose under a textured occluder that least squares follows",
          "[trackers][template]") {
  // Not a structured binding: C++17 lambdas cannot capture one.
  const FrontalTemplate frontal;
  const Pose& pose = frontal.pose;
  const facetrack::HeadTemplate& head = frontal.head;
  // A picture held over the subject's right half of the face (a third of
  // it): the face itself, shifted 12 px, so that its texture is a face's.
  cv::Mat occluded = frontal.frame.clone();
  const cv::Rect patch(220, 150, 95, 190);
  frontal.frame(patch + cv::Point(12, 4)).copyTo(occluded(patch));
  const std::vector<Eigen::Vector3d> points = facetrack::TemplatePoints(head, frontal.shape, Candide().triangles);
  const Pose start(0.5 * kDeg, -0.5 * kDeg, 0.0, 130.5, 321.0, 239.5);  // As the optical flow leaves it.
  auto refine = [&](facetrack::RobustLoss::Kind loss) {
    facetrack::TemplateTrackerOptions options;
    options.loss = loss;
    return facetrack::RefinePose(facetrack::test::SmoothFloat(occluded), head, points,
                                 facetrack::InitialTemplateState(head), start, kWeak, options);
  };
  auto error_px = [&](const Pose& p) {
    return std::max({std::abs(p.tx() - pose.tx()), std::abs(p.ty() - pose.ty()), std::abs(p.scale() - pose.scale())});
  };
  const facetrack::TemplateResult robust = refine(facetrack::RobustLoss::Kind::kGemanMcClure);
  const facetrack::TemplateResult least_squares = refine(facetrack::RobustLoss::Kind::kNone);
  INFO("Geman-McClure " << error_px(robust.pose) << " px, least squares " << error_px(least_squares.pose) << " px");
  REQUIRE(robust.summary.usable);
  CHECK(error_px(robust.pose) < 0.3);
  for (int k = 0; k < 3; ++k) CHECK(std::abs(Deg(robust.pose.params[k] - pose.params[k])) < 0.5);
  CHECK(error_px(least_squares.pose) > 2.0 * error_px(robust.pose));
}

TEST_CASE("The pipeline tracks a short rendered sequence", "[trackers][pipeline]") {
  facetrack::Pipeline pipeline(Candide(), facetrack::test::WeakOptions());
  std::string error;
  REQUIRE(pipeline.Init(&error));
  double max_rotation_error_deg = 0.0, max_translation_drift_px = 0.0;
  Eigen::Vector2d first_offset = Eigen::Vector2d::Zero();
  for (int f = 0; f < 40; ++f) {
    const double t = f / 40.0;
    const Pose truth(6 * kDeg * std::sin(2 * facetrack::kPi * t), 15 * kDeg * std::sin(2 * facetrack::kPi * t), 0.0,
                     130.0, 320.0 + 30.0 * std::sin(2 * facetrack::kPi * t), 240.0);
    const facetrack::FrameResult r = pipeline.Track(facetrack::test::RenderAt(truth));
    REQUIRE(r.has_pose());
    CHECK((r.status == facetrack::FrameStatus::kPlaced) == (f == 0));
    for (int k = 0; k < 3; ++k)
      max_rotation_error_deg = std::max(max_rotation_error_deg, std::abs(Deg(r.pose.params[k] - truth.params[k])));
    const Eigen::Vector2d offset(r.pose.tx() - truth.tx(), r.pose.ty() - truth.ty());
    if (f == 0) first_offset = offset;
    max_translation_drift_px = std::max(max_translation_drift_px, (offset - first_offset).norm());
  }
  // The detector's placement error stays; tracking adds little to it.
  CHECK(max_rotation_error_deg < 4.0);
  CHECK(max_translation_drift_px < 4.0);
}

TEST_CASE("A pipeline started at a given pose tracks from it, without the detector", "[trackers][pipeline]") {
  facetrack::Pipeline pipeline(Candide(), facetrack::test::WeakOptions());
  std::string error;
  REQUIRE(pipeline.Init(&error));
  auto truth_at = [](int f) {
    const double t = f / 40.0;
    return Pose(6 * kDeg * std::sin(2 * facetrack::kPi * t), 15 * kDeg * std::sin(2 * facetrack::kPi * t), 0.0, 130.0,
                320.0 + 30.0 * std::sin(2 * facetrack::kPi * t), 240.0);
  };
  // A start the detector could not give: a third of the way into the motion.
  pipeline.StartAt(truth_at(5));
  double max_rotation_error_deg = 0.0, max_translation_error_px = 0.0;
  for (int f = 5; f < 45; ++f) {
    const Pose truth = truth_at(f);
    const facetrack::FrameResult r = pipeline.Track(facetrack::test::RenderAt(truth));
    REQUIRE(r.has_pose());
    CHECK((r.status == facetrack::FrameStatus::kPlaced) == (f == 5));
    if (f == 5) {
      for (int k = 0; k < Pose::kSize; ++k) CHECK(r.pose.params[k] == truth.params[k]);
    }
    for (int k = 0; k < 3; ++k)
      max_rotation_error_deg = std::max(max_rotation_error_deg, std::abs(Deg(r.pose.params[k] - truth.params[k])));
    max_translation_error_px =
        std::max(max_translation_error_px, std::hypot(r.pose.tx() - truth.tx(), r.pose.ty() - truth.ty()));
  }
  INFO("max rotation error " << max_rotation_error_deg << " deg, translation " << max_translation_error_px << " px");
  // Absolute errors: no placement error to carry.
  CHECK(max_rotation_error_deg < 1.0);
  CHECK(max_translation_error_px < 1.0);
  // Forgotten once used: a restart detects the face again, here 21 px to the
  // left of the start given.
  pipeline.Restart();
  const facetrack::FrameResult again = pipeline.Track(facetrack::test::RenderAt(Pose(0, 0, 0, 130.0, 320.0, 240.0)));
  REQUIRE(again.status == facetrack::FrameStatus::kPlaced);
  CHECK(std::abs(again.pose.tx() - 320.0) < 5.0);
}

TEST_CASE("A bright hand crossing a low-contrast face does not lose the head where the flow agrees",
          "[trackers][pipeline]") {
  // The face of the test above made faint (a quarter of its contrast), a
  // bright textured patch sliding in from the image left until it covers
  // the subject's right cheek and eye, while the head turns a little.
  auto truth_at = [](int f) { return Pose(0.0, 0.2 * kDeg * f, 0.0, 130.0, 320.0, 240.0); };
  auto frame_at = [&](int f) {
    cv::Mat faint;
    facetrack::test::RenderAt(truth_at(f)).convertTo(faint, -1, 0.25, 0.75 * 128.0);
    const int right = std::min(315, 200 + 8 * f);
    cv::Mat hand = faint(cv::Rect(180, 200, right - 180, 90));
    cv::RNG rng(f);
    rng.fill(hand, cv::RNG::UNIFORM, cv::Scalar::all(190), cv::Scalar::all(230));
    return faint;
  };
  auto track = [&](double occluded_agreement_px, double* max_error_deg) {
    facetrack::PipelineOptions options = facetrack::test::WeakOptions();
    options.occluded_agreement_px = occluded_agreement_px;
    facetrack::Pipeline pipeline(Candide(), options);
    std::string error;
    REQUIRE(pipeline.Init(&error));
    pipeline.StartAt(truth_at(0));
    int losses = 0;
    *max_error_deg = 0.0;
    for (int f = 0; f < 30; ++f) {
      const facetrack::FrameResult r = pipeline.Track(frame_at(f));
      losses += r.head_lost;
      if (!r.has_pose()) continue;
      for (int k = 0; k < 3; ++k)
        *max_error_deg = std::max(*max_error_deg, std::abs(Deg(r.pose.params[k] - truth_at(f).params[k])));
    }
    return losses;
  };
  double error_deg = 0.0, thesis_error_deg = 0.0;
  const int losses = track(1.0, &error_deg);
  const int thesis_losses = track(0.0, &thesis_error_deg);
  INFO("head losses " << losses << " (eq. 26 alone: " << thesis_losses << "), max rotation error " << error_deg
                      << " deg (" << thesis_error_deg << ")");
  CHECK(losses == 0);
  CHECK(error_deg < 1.0);
  CHECK(thesis_losses > 0);
}

TEST_CASE("The pipeline follows a face that crosses the frame and grows", "[trackers][pipeline]") {
  // The Lucas-Kanade pyramids cover a region around the face that moves
  // with it and changes size as it grows: the face must be followed through
  // both, as on the whole frame.
  facetrack::Pipeline pipeline(Candide(), facetrack::test::WeakOptions());
  std::string error;
  REQUIRE(pipeline.Init(&error));
  Eigen::Vector2d first_offset = Eigen::Vector2d::Zero();
  double first_scale_ratio = 1.0, max_drift_px = 0.0, max_scale_drift = 0.0, max_motion_error_px = 0.0;
  const Eigen::Matrix3Xd shape = NeutralShape();
  auto truth_at = [](int f) { return Pose(0.0, 0.0, 0.0, 85.0 + 0.8 * f, 260.0 + 3.0 * f, 320.0 - 3.0 * f); };
  for (int f = 0; f < 50; ++f) {
    const Pose truth = truth_at(f);
    const facetrack::FrameResult r = pipeline.Track(facetrack::test::RenderAt(truth));
    INFO("frame " << f);
    REQUIRE(r.has_pose());
    CHECK((r.status == facetrack::FrameStatus::kPlaced) == (f == 0));
    if (f >= 2) {
      // eq. 36's motion from the optical flow against the vertices' true motion.
      const facetrack::PoseCamera<double> now(truth.data(), kWeak), before(truth_at(f - 1).data(), kWeak);
      double motion = 0.0;
      for (int i = 0; i < shape.cols(); ++i)
        motion += (now.Project(shape.col(i)) - before.Project(shape.col(i))).norm();
      motion /= shape.cols();
      max_motion_error_px = std::max(max_motion_error_px, std::abs(r.motion_px - motion));
    }
    const Eigen::Vector2d offset(r.pose.tx() - truth.tx(), r.pose.ty() - truth.ty());
    const double scale_ratio = r.pose.scale() / truth.scale();
    if (f == 0) {
      first_offset = offset;
      first_scale_ratio = scale_ratio;
    }
    max_drift_px = std::max(max_drift_px, (offset - first_offset).norm());
    max_scale_drift = std::max(max_scale_drift, std::abs(scale_ratio - first_scale_ratio));
  }
  CHECK(max_drift_px < 3.0);
  CHECK(max_scale_drift < 0.03);
  CHECK(max_motion_error_px < 0.5);
}

TEST_CASE("A face that leaves the picture is re-acquired within a few frames of its return", "[trackers][pipeline]") {
  facetrack::Pipeline pipeline(Candide(), facetrack::test::WeakOptions());
  std::string error;
  REQUIRE(pipeline.Init(&error));
  cv::Mat empty;
  facetrack::test::Face().background.convertTo(empty, CV_8UC3);
  const Pose pose(0.0, 0.0, 0.0, 130.0, 320.0, 240.0);
  int f = 0;
  for (; f < 5; ++f) REQUIRE(pipeline.Track(facetrack::test::RenderAt(pose)).has_pose());
  // Gone for ten frames.
  bool lost = false;
  for (int k = 0; k < 10; ++k) lost = !pipeline.Track(empty).has_pose() || lost;
  CHECK(lost);
  CHECK_FALSE(pipeline.Track(empty).has_pose());
  // Back, a little elsewhere.
  const Pose back(0.0, 5 * kDeg, 0.0, 125.0, 300.0, 250.0);
  int frames_to_reacquire = -1;
  for (int k = 0; k < 10; ++k) {
    const facetrack::FrameResult r = pipeline.Track(facetrack::test::RenderAt(back));
    if (r.has_pose()) {
      frames_to_reacquire = k;
      break;
    }
  }
  CHECK(frames_to_reacquire >= 0);
  CHECK(frames_to_reacquire <= 2);
}

TEST_CASE("A face back at another size is re-acquired by the search at every size", "[trackers][pipeline]") {
  // Gone, then back at about half its size elsewhere: outside the sizes
  // a re-detection looks for first, so seen on the redetect_full_search_every-th
  // failed try at the latest and placed on the next (its eyes are searched a
  // frame later, so that no frame pays for both): in its second frame when
  // every try searches every size.
  cv::Mat empty;
  facetrack::test::Face().background.convertTo(empty, CV_8UC3);
  for (const int every : {1, 4}) {
    facetrack::PipelineOptions options = facetrack::test::WeakOptions();
    options.init.redetect_full_search_every = every;
    facetrack::Pipeline pipeline(Candide(), options);
    std::string error;
    REQUIRE(pipeline.Init(&error));
    const cv::Mat near = facetrack::test::RenderAt(Pose(0.0, 0.0, 0.0, 160.0, 320.0, 240.0));
    for (int f = 0; f < 3; ++f) REQUIRE(pipeline.Track(near).has_pose());
    for (int k = 0; k < 5; ++k) pipeline.Track(empty);
    REQUIRE_FALSE(pipeline.tracking());
    const Pose back(0.0, 0.0, 0.0, 80.0, 430.0, 180.0);
    int frames_to_reacquire = -1;
    for (int k = 0; k < 10 && frames_to_reacquire < 0; ++k) {
      const facetrack::FrameResult r = pipeline.Track(facetrack::test::RenderAt(back));
      if (r.has_pose()) {
        frames_to_reacquire = k;
        // The landmarks place it within 2 %. The eyes' re-detection on this
        // 98 px face is coarser, and moves with the search's history: 2 to
        // 14 % (86.2, 81.8, 87.9 and 91.0 for 80, from near faces of 150 and
        // 160 and both schedules, before and after the working scale).
        const double tolerance = facetrack::LandmarkDetector::Available() ? 0.05 : 0.15;
        CHECK(r.pose.scale() == Approx(back.scale()).epsilon(tolerance));
        CHECK(std::abs(r.pose.tx() - back.tx()) < 6.0);
      }
    }
    INFO("redetect_full_search_every " << every << ": placed in frame " << frames_to_reacquire);
    CHECK(frames_to_reacquire >= 0);
    CHECK(frames_to_reacquire <= every);
  }
}

TEST_CASE("A large face in a large frame is tracked at a reduced size, its poses in the frame's pixels",
          "[trackers][pipeline]") {
  // The scene of a 640x480 frame seen at twice the resolution, beside the
  // optical axis of a pinhole: a face 317 px wide (reduced by 2 to 159 px),
  // and one 238 px wide (reduced by 1.5, between the frame's pixels).
  const facetrack::Camera camera = facetrack::Camera::Pinhole(1280.0, 1280.0, 639.5, 479.5);
  cv::Mat background;
  cv::resize(facetrack::test::Face().background, background, cv::Size(1280, 960), 0, 0, cv::INTER_LINEAR);
  const Eigen::Matrix3Xd shape = Candide().Deform(facetrack::test::Face().identity,
                                                  Eigen::VectorXd::Zero(Candide().animation_units.size()));
  facetrack::PipelineOptions options;
  options.camera.fx = 1280.0;
  for (const auto& [scale, factor] : {std::pair<double, double>{260.0, 2.0}, {195.0, 1.5}}) {
    auto truth_at = [scale = scale](int f) {
      const double t = f / 30.0;
      return Pose(6 * kDeg * std::sin(2 * facetrack::kPi * t), 15 * kDeg * std::sin(2 * facetrack::kPi * t), 0.0,
                  scale, 760.0 + 40.0 * std::sin(2 * facetrack::kPi * t), 480.0);
    };
    for (const bool from_detector : {true, false}) {
      INFO("scale " << scale << (from_detector ? ", from the detector" : ", from the true pose"));
      facetrack::Pipeline pipeline(Candide(), options);
      std::string error;
      REQUIRE(pipeline.Init(&error));
      if (!from_detector) pipeline.StartAt(truth_at(0));
      double max_rotation_error_deg = 0.0, max_translation_error_px = 0.0;
      for (int f = 0; f < 30; ++f) {
        const Pose truth = truth_at(f);
        cv::Mat frame;
        facetrack::test::Face().head->Render(shape, truth, camera, background).bgr.convertTo(frame, CV_8UC3);
        const facetrack::FrameResult r = pipeline.Track(frame);
        REQUIRE(r.has_pose());
        CHECK(pipeline.working_scale().factor == factor);  // working_face_px 160.
        for (int k = 0; k < 3; ++k) {
          max_rotation_error_deg =
              std::max(max_rotation_error_deg, std::abs(Deg(r.pose.params[k] - truth.params[k])));
        }
        max_translation_error_px =
            std::max(max_translation_error_px, std::hypot(r.pose.tx() - truth.tx(), r.pose.ty() - truth.ty()));
        if (f == 0 && !from_detector) CHECK(r.pose.scale() == Approx(scale));
      }
      // The camera the caller sees is the frame's, not the reduced one's.
      CHECK(pipeline.camera().fx == 1280.0);
      CHECK(pipeline.camera().cx == 639.5);
      INFO("max rotation error " << max_rotation_error_deg << " deg, translation " << max_translation_error_px
                                 << " px");
      // From the truth: as the 640x480 test's 1 deg and 1 px, the pixels
      // the frame's. From the detector: its placement error stays.
      CHECK(max_rotation_error_deg < (from_detector ? 4.0 : 1.0));
      CHECK(max_translation_error_px < (from_detector ? 12.0 : 2.0));
    }
  }
}

TEST_CASE("The pipeline takes grey, colour, BGRA and 16-bit frames", "[trackers][pipeline]") {
  const cv::Mat bgr = facetrack::test::RenderAt(Pose(0.0, 0.0, 0.0, 130.0, 320.0, 240.0));
  const cv::Mat grey = facetrack::test::Gray(bgr);
  cv::Mat bgra, deep;
  cv::cvtColor(bgr, bgra, cv::COLOR_BGR2BGRA);
  bgr.convertTo(deep, CV_16UC3, 257.0);
  for (const cv::Mat* frame : {&grey, &bgr, static_cast<const cv::Mat*>(&bgra), static_cast<const cv::Mat*>(&deep)}) {
    facetrack::Pipeline pipeline(Candide(), facetrack::test::WeakOptions());
    std::string error;
    REQUIRE(pipeline.Init(&error));
    INFO("channels " << frame->channels() << ", depth " << frame->depth());
    CHECK(pipeline.Track(*frame).has_pose());
    const facetrack::FrameResult r = pipeline.Track(*frame);
    CHECK(r.has_pose());
    CHECK(r.pose.scale() == Approx(130.0).epsilon(0.1));
  }
}

TEST_CASE("The pipeline refuses an empty, a float and a two-channel frame with a message, and tracks on",
          "[trackers][pipeline]") {
  const cv::Mat bgr = facetrack::test::RenderAt(Pose(0.0, 0.0, 0.0, 130.0, 320.0, 240.0));
  facetrack::Pipeline pipeline(Candide(), facetrack::test::WeakOptions());
  std::string error;
  REQUIRE(pipeline.Init(&error));
  REQUIRE(pipeline.Track(bgr).status == facetrack::FrameStatus::kPlaced);
  cv::Mat floats, two(bgr.size(), CV_8UC2, cv::Scalar(0, 0));
  bgr.convertTo(floats, CV_32FC3);
  const std::pair<cv::Mat, std::string> bad[] = {{cv::Mat(), "the frame is empty"},
                                                 {floats, "the frame is not 8-bit or 16-bit (OpenCV depth 5)"},
                                                 {two, "the frame has 2 channels, not 1, 3 or 4"}};
  for (const auto& [frame, message] : bad) {
    const facetrack::FrameResult r = pipeline.Track(frame);
    CHECK(r.status == facetrack::FrameStatus::kBadFrame);
    CHECK_FALSE(r.has_pose());
    CHECK(r.error == message);
  }
  // The head is still held: the next good frame is tracked, not placed again.
  const facetrack::FrameResult next = pipeline.Track(bgr);
  CHECK(next.status == facetrack::FrameStatus::kTracked);
  CHECK(next.frame == 5);
}

TEST_CASE("A Pipeline moved goes on tracking from where it was", "[trackers][pipeline]") {
  const cv::Mat frame = facetrack::test::RenderAt(Pose(0.0, 0.0, 0.0, 130.0, 320.0, 240.0));
  std::string error;
  facetrack::Pipeline reference(Candide(), facetrack::test::WeakOptions());
  facetrack::Pipeline first(Candide(), facetrack::test::WeakOptions());
  REQUIRE(reference.Init(&error));
  REQUIRE(first.Init(&error));
  REQUIRE(reference.Track(frame).status == facetrack::FrameStatus::kPlaced);
  REQUIRE(first.Track(frame).status == facetrack::FrameStatus::kPlaced);
  const facetrack::FrameResult expected = reference.Track(frame);
  REQUIRE(expected.status == facetrack::FrameStatus::kTracked);
  std::vector<facetrack::Pipeline> pipelines;
  pipelines.push_back(std::move(first));
  const facetrack::FrameResult r = pipelines[0].Track(frame);
  CHECK(r.status == facetrack::FrameStatus::kTracked);
  CHECK(r.frame == 2);
  for (int k = 0; k < facetrack::Pose::kSize; ++k) CHECK(r.pose.params[k] == expected.pose.params[k]);
  // Assignable from a new one: a slot reset to a fresh pipeline.
  pipelines[0] = facetrack::Pipeline(Candide(), facetrack::test::WeakOptions());
  REQUIRE(pipelines[0].Init(&error));
  CHECK(pipelines[0].Track(frame).status == facetrack::FrameStatus::kPlaced);
}

TEST_CASE("A Pipeline keeps its own model, or shares one: the caller's copy may go", "[trackers][pipeline]") {
  const cv::Mat frame = facetrack::test::RenderAt(Pose(0.0, 0.0, 0.0, 130.0, 320.0, 240.0));
  std::string error;
  std::vector<facetrack::Pipeline> pipelines;
  {
    const facetrack::CandideModel model = Candide();  // Gone at the end of the block.
    pipelines.emplace_back(model, facetrack::test::WeakOptions());
    auto shared = std::make_shared<const facetrack::CandideModel>(Candide());
    pipelines.emplace_back(shared, facetrack::test::WeakOptions());
    pipelines.emplace_back(shared, facetrack::test::WeakOptions());
    CHECK(&pipelines[1].model() == &pipelines[2].model());
  }
  for (facetrack::Pipeline& p : pipelines) {
    REQUIRE(p.Init(&error));
    CHECK(p.Track(frame).status == facetrack::FrameStatus::kPlaced);
    CHECK(p.Track(frame).status == facetrack::FrameStatus::kTracked);
    CHECK(p.model().NumVertices() == 113);
  }
}

TEST_CASE("PipelineOptions::Check rejects absurd values", "[trackers][pipeline]") {
  std::string error;
  facetrack::PipelineOptions options = facetrack::test::WeakOptions();
  CHECK(options.Check(&error));
  options.templ.grid.grid_step_px = 0;
  CHECK_FALSE(options.Check(&error));
  CHECK(error.find("grid_step_px") != std::string::npos);
  options = facetrack::test::WeakOptions();
  options.flow.window_px = 4;
  CHECK_FALSE(options.Check(&error));
  options = facetrack::test::WeakOptions();
  options.use_optical_flow = options.use_template = false;
  CHECK_FALSE(options.Check(&error));
  for (double weight : {-0.1, 1.5}) {
    options = facetrack::test::WeakOptions();
    options.expression_point_weight = weight;
    CHECK_FALSE(options.Check(&error));
    CHECK(error.find("expression_point_weight") != std::string::npos);
  }
  options = facetrack::test::WeakOptions();
  options.working_face_px = 20;
  CHECK_FALSE(options.Check(&error));
  CHECK(error.find("working_face_px must be 0 (never reduced) or >= 48, got 20") != std::string::npos);
  options = facetrack::test::WeakOptions();
  options.max_detection_width_px = 100;
  CHECK_FALSE(options.Check(&error));
  CHECK(error.find("max_detection_width_px") != std::string::npos);
  options = facetrack::test::WeakOptions();
  options.templ.grid.min_grid_step = -0.1;
  CHECK_FALSE(options.Check(&error));
  CHECK(error.find("min_grid_step") != std::string::npos);
}
