#include <facetrack/test/catch.h>  // First: see the header.

#include <cmath>
#include <filesystem>
#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <facetrack/core/wfm_parser.h>
#include <facetrack/tools/common/csv.h>
#include <facetrack/tools/eval/evaluate.h>
#include <facetrack/tools/synth/head_renderer.h>
#include <facetrack/tools/synth/sequence.h>

namespace {

constexpr double kDeg = facetrack::kRadiansPerDegree;  // 10 * kDeg: ten degrees.

const facetrack::CandideModel& Model() {
  static const facetrack::CandideModel model = [] {
    facetrack::CandideModel m;
    std::string error;
    REQUIRE(facetrack::LoadWfm(std::string(FACETRACK_TEST_DATA_DIR) + "/models/candide3.wfm", &m, &error));
    return m;
  }();
  return model;
}

// A synthetic texture: white with a black dot at the photo position of one vertex.
struct DotHead {
  facetrack::Pose photo_pose{0, 0, 0, 200.0, 300.0, 300.0};
  cv::Mat photo;
  explicit DotHead(int vertex) : photo(600, 600, CV_8UC3, cv::Scalar(255, 255, 255)) {
    const Eigen::Vector2d p =
        facetrack::ProjectWeakPerspective(photo_pose, Eigen::Vector3d(Model().vertices.col(vertex)));
    cv::circle(photo, cv::Point(cvRound(p.x() * 16), cvRound(p.y() * 16)), 2 * 16, cv::Scalar(0, 0, 0), cv::FILLED,
               cv::LINE_AA, 4);  // Sub-pixel centre.
  }
};

// Centroid of the dark pixels of an image.
Eigen::Vector2d DarkCentroid(const cv::Mat& bgr32) {
  cv::Mat grey;
  cv::cvtColor(bgr32, grey, cv::COLOR_BGR2GRAY);
  double sx = 0, sy = 0, n = 0;
  for (int y = 0; y < grey.rows; ++y) {
    for (int x = 0; x < grey.cols; ++x) {
      const double w = std::max(0.0, 128.0 - grey.at<float>(y, x));
      sx += w * x;
      sy += w * y;
      n += w;
    }
  }
  REQUIRE(n > 0);
  return {sx / n, sy / n};
}

std::vector<facetrack::TrackingRow> Series(int n, double offset_rx_deg, double offset_tx_px) {
  std::vector<facetrack::TrackingRow> rows;
  for (int i = 0; i < n; ++i) {
    facetrack::TrackingRow r;
    r.frame = i + 1;
    r.success = true;
    r.pose = facetrack::Pose((5.0 * std::sin(i * 0.3) + offset_rx_deg) * kDeg, 0.1, -0.05, 150.0, 320.0 + offset_tx_px,
                             240.0);
    r.aus = std::vector<double>(10, 0.0);
    r.aus[1] = 0.3 * std::sin(i * 0.2) + 0.3;
    rows.push_back(r);
  }
  return rows;
}

}  // namespace

TEST_CASE("A vertex rendered at a known pose lands where the projection says, both cameras", "[tools][synth]") {
  const int vertex = 2;  // Mid-forehead: on a flat part, never hidden at these poses.
  const DotHead dot(vertex);
  const facetrack::TexturedHead head(Model(), dot.photo, Model().vertices, dot.photo_pose);
  const cv::Mat background(480, 640, CV_32FC3, cv::Scalar::all(255));
  const facetrack::Pose pose(10 * kDeg, -20 * kDeg, 5 * kDeg, 150.0, 330.0, 250.0);
  for (const facetrack::Camera& camera :
       {facetrack::Camera::WeakPerspective(), facetrack::Camera::Pinhole(650.0, 650.0, 319.5, 239.5),
        facetrack::Camera::Pinhole(500.0, 520.0, 250.0, 300.0)}) {
    const facetrack::TexturedHead::Frame frame = head.Render(Model().vertices, pose, camera, background);
    const Eigen::Vector2d expected =
        facetrack::PoseCamera<double>(pose.data(), camera).Project(Model().vertices.col(vertex));
    const Eigen::Vector2d found = DarkCentroid(frame.bgr);
    INFO(camera.Describe() << " expected " << expected.transpose() << " found " << found.transpose());
    CHECK((found - expected).norm() < 1.0);
  }
}

TEST_CASE("A sequence scaled to a larger frame shows the same scene, each point where the scaling puts it",
          "[tools][synth]") {
  facetrack::SequenceSpec spec = facetrack::StandardSet().front();
  spec.focal_px = 600.0;
  spec.occluder_from = cv::Point2d(100, 200);
  const facetrack::SequenceSpec hd = facetrack::ScaledTo(spec, 1280, 720);  // k = 1.5, 160 px of margin on each side.
  CHECK(hd.width == 1280);
  CHECK(hd.height == 720);
  CHECK(hd.focal_px == Approx(900.0));
  CHECK(hd.occluder_from.x == Approx(1.5 * 100 + 0.25 + 160));
  for (double frame : {0.0, 17.0, 60.5}) {
    const facetrack::Pose a = facetrack::PoseAt(spec, frame), b = facetrack::PoseAt(hd, frame);
    const facetrack::PoseCamera<double> small(a.data(), spec.MakeCamera()), large(b.data(), hd.MakeCamera());
    for (int v : {2, 20, 53, 64}) {
      const Eigen::Vector2d p = small.Project(Model().vertices.col(v)), q = large.Project(Model().vertices.col(v));
      CHECK(q.x() == Approx(1.5 * p.x() + 0.25 + 160.0));
      CHECK(q.y() == Approx(1.5 * p.y() + 0.25));
    }
  }
}

TEST_CASE("A rendered sequence is deterministic and its ground truth round-trips the CSV", "[tools][synth]") {
  facetrack::SequenceSpec spec = facetrack::StandardSet()[8];  // lenna_yrot_normal
  REQUIRE(spec.name == "lenna_yrot_normal");
  spec.frames = 3;
  spec.width = 160;
  spec.height = 120;
  spec.pose[facetrack::Pose::kScale].base = 40.0;
  spec.pose[facetrack::Pose::kTx].base = 80.0;
  spec.pose[facetrack::Pose::kTy].base = 60.0;
  std::string error;
  REQUIRE(spec.Check(&error));
  const DotHead dot(5);
  const facetrack::TexturedHead head(Model(), dot.photo, Model().vertices, dot.photo_pose);
  const Eigen::VectorXd shape = Eigen::VectorXd::Zero(Model().shape_units.size());
  const cv::Mat background(100, 100, CV_8UC3, cv::Scalar(10, 20, 30));
  facetrack::SequenceRenderer a(spec, Model(), head, shape, background), b(spec, Model(), head, shape, background);
  const std::string path = "/tmp/facetrack_test_truth.csv";
  facetrack::TrackingCsvWriter csv(path, facetrack::TrackedAnimationUnits(), true, false);
  REQUIRE(csv.Open(&error));
  std::vector<facetrack::TrackingRow> written;
  for (int f = 0; f < spec.frames; ++f) {
    facetrack::TrackingRow ra, rb;
    const cv::Mat fa = a.Render(f, &ra), fb = b.Render(f, &rb);
    CHECK(cv::norm(fa, fb, cv::NORM_INF) == 0.0);  // Same seed, same noise.
    csv.Write(ra);
    written.push_back(ra);
  }
  REQUIRE(csv.Close(&error));
  std::vector<facetrack::TrackingRow> read;
  REQUIRE(facetrack::ReadTrackingCsv(path, facetrack::TrackedAnimationUnits(), &read, &error));
  REQUIRE(read.size() == written.size());
  for (size_t i = 0; i < read.size(); ++i) {
    CHECK(read[i].frame == written[i].frame);
    for (int k = 0; k < 6; ++k) CHECK(read[i].pose.params[k] == Approx(written[i].pose.params[k]).margin(1e-6));
    CHECK(read[i].occluded.value() == Approx(written[i].occluded.value()).margin(1e-5));
  }
  CHECK(written[1].pose.ry() == Approx(30 * kDeg * std::sin(2 * facetrack::kPi / 100.0)).margin(1e-9));
}

TEST_CASE("Every sequence of the standard set starts neutral, and frontal but the turned starts",
          "[tools][synth]") {
  // The initialisation cuts the mouth and eyebrow templates from a neutral
  // face (4.3): frame 1 must be one. It places a frontal model (4.2.1)
  // unless the face is clearly turned: the *_turned_start sequences begin
  // at ry 20, rx -10, rz 8 degrees to measure that; all others frontal.
  int turned = 0;
  for (const facetrack::SequenceSpec& spec : facetrack::StandardSet()) {
    INFO(spec.name);
    const facetrack::Pose pose = facetrack::PoseAt(spec, 0.0);
    if (spec.name.find("_turned_start") != std::string::npos) {
      ++turned;
      CHECK(pose.ry() == Approx(20 * facetrack::kRadiansPerDegree));
      CHECK(pose.rx() == Approx(-10 * facetrack::kRadiansPerDegree));
      CHECK(pose.rz() == Approx(8 * facetrack::kRadiansPerDegree));
    } else {
      for (int k = 0; k < 3; ++k) CHECK(std::abs(pose.params[k]) < 1e-9);
    }
    for (const double alpha : facetrack::AnimationAt(spec, 0.0)) CHECK(std::abs(alpha) < 1e-9);
  }
  CHECK(turned == 2);
}

TEST_CASE("An occluder's covered share of the face is measured", "[tools][synth]") {
  facetrack::SequenceSpec spec;
  spec.name = "occ";
  spec.frames = 2;
  spec.occluder = facetrack::OccluderShape::kSquare;
  spec.occluder_size_px = 60.0;
  spec.occluder_from = spec.occluder_to = {320, 240};  // On the face's middle.
  const DotHead dot(5);
  const facetrack::TexturedHead head(Model(), dot.photo, Model().vertices, dot.photo_pose);
  facetrack::SequenceRenderer renderer(spec, Model(), head, Eigen::VectorXd::Zero(Model().shape_units.size()),
                                       cv::Mat(480, 640, CV_8UC3, cv::Scalar::all(0)));
  facetrack::TrackingRow truth;
  renderer.Render(0, &truth);
  // A 60x60 square on a face of about 160 x 250 px covers some 9 %.
  CHECK(truth.occluded.value() > 0.05);
  CHECK(truth.occluded.value() < 0.15);
}

TEST_CASE("The standard set's textured occluders cover up to about a third of the face, not flat",
          "[tools][synth]") {
  // A textured background, so that the occluders take its structure.
  cv::Mat background(480, 640, CV_8UC3);
  cv::randu(background, cv::Scalar::all(0), cv::Scalar::all(255));
  cv::GaussianBlur(background, background, cv::Size(0, 0), 3.0);
  const DotHead dot(5);
  const facetrack::TexturedHead head(Model(), dot.photo, Model().vertices, dot.photo_pose);
  for (const facetrack::SequenceSpec& standard : facetrack::StandardSet()) {
    if (standard.name != "takeo_occlusion_photo" && standard.name != "takeo_occlusion_hand") continue;
    facetrack::SequenceSpec spec = standard;
    spec.noise_sigma = 0.0;
    facetrack::SequenceRenderer renderer(spec, Model(), head, Eigen::VectorXd::Zero(Model().shape_units.size()),
                                         background);
    facetrack::TrackingRow truth;
    double most = 0.0;
    int most_at = 0;
    cv::Mat middle;
    for (int f = 0; f < spec.frames; f += 5) {
      const cv::Mat frame = renderer.Render(f, &truth);
      if (truth.occluded.value() > most) {
        most = truth.occluded.value();
        most_at = f;
        middle = frame;
      }
    }
    INFO(spec.name << ": at most " << most << " of the face covered");
    CHECK(most > 0.25);
    CHECK(most < 0.36);
    // The occluder's middle has the background's structure: not one colour.
    const cv::Point2d c =
        spec.occluder_from + most_at / (spec.frames - 1.0) * (spec.occluder_to - spec.occluder_from);
    cv::Mat grey;
    cv::cvtColor(middle(cv::Rect(cvRound(c.x) - 10, cvRound(c.y) + 5, 20, 20)), grey, cv::COLOR_BGR2GRAY);
    cv::Scalar mean, stddev;
    cv::meanStdDev(grey, mean, stddev);
    CHECK(stddev[0] > 1.0);  // A flat paint has 0 (no grain is added to these two).
  }
}

TEST_CASE("The evaluator gives zeros on the truth and a known offset on a shifted copy", "[tools][eval]") {
  const auto truth = Series(50, 0.0, 0.0);
  const facetrack::SequenceErrors same = facetrack::Evaluate("s", truth, truth);
  for (int k = 0; k < 6; ++k) CHECK(same.rms[k] == 0.0);
  CHECK(same.lost_frames == 0);
  CHECK(same.au_rms[1] == 0.0);
  CHECK(same.au_correlation[1] == Approx(1.0));
  const facetrack::SequenceErrors shifted = facetrack::Evaluate("s", Series(50, 2.0, 3.0), truth);
  CHECK(shifted.rms[0] == Approx(2.0));
  CHECK(shifted.mae[0] == Approx(2.0));
  CHECK(shifted.rms[4] == Approx(3.0));
  CHECK(shifted.e_rot() == Approx(2.0));
  CHECK(shifted.e_trans() == Approx(3.0));
}

TEST_CASE("The evaluator's numbers match hand computation, losses included", "[tools][eval]") {
  auto truth = Series(10, 0.0, 0.0);
  auto tracked = truth;
  // Frames 2-3 fail, frame 6 is off by 20 degrees (lost), frame 9 is missing:
  // three head losses, four lost frames. Frames 1 and 4 are 1 and 3 degrees off.
  tracked[1].success = tracked[2].success = false;
  tracked[5].pose.params[1] += 20 * kDeg;
  tracked.erase(tracked.begin() + 8);
  tracked[0].pose.params[2] += 1 * kDeg;
  tracked[3].pose.params[2] -= 3 * kDeg;
  const facetrack::SequenceErrors e = facetrack::Evaluate("hand", tracked, truth);
  CHECK(e.frames == 10);
  CHECK(e.lost_frames == 4);
  CHECK(e.head_losses == 3);
  // rz over the 6 kept frames: sqrt((1 + 9) / 6), MAE (1 + 3) / 6.
  CHECK(e.rms[2] == Approx(std::sqrt(10.0 / 6.0)));
  CHECK(e.mae[2] == Approx(4.0 / 6.0));
  CHECK(e.rms[1] == Approx(0.0).margin(1e-9));
  // A translation of more than a quarter face (0.305 * s = 45.75 px) is lost too.
  tracked = truth;
  tracked[4].pose.params[4] += 46.0;
  CHECK(facetrack::Evaluate("t", tracked, truth).lost_frames == 1);
  tracked[4].pose.params[4] -= 1.0;
  CHECK(facetrack::Evaluate("t", tracked, truth).lost_frames == 0);
  // The mean over sequences (eq. 50).
  const facetrack::SequenceErrors m = facetrack::MeanOver({e, facetrack::Evaluate("z", truth, truth)});
  CHECK(m.rms[2] == Approx(std::sqrt(10.0 / 6.0) / 2));
  CHECK(m.head_losses == 3);
}

TEST_CASE("Boston ground truth is read and re-referenced to the first frame", "[tools][eval]") {
  const std::string path = "/tmp/facetrack_test_bu.dat";
  {
    std::ofstream out(path);
    out << "header row to skip\n";
    out << "1 0 0 0 10 -5 30\n";  // roll 10, pitch -5, yaw 30
    out << "2 0 0 0 12 -5 35\n";
    out << "3 0 0 0 10 0 30\n";
  }
  const double signs[3] = {1, 1, 1};
  std::vector<facetrack::TrackingRow> rows;
  std::string error;
  REQUIRE(facetrack::ReadBostonGroundTruth(path, signs, &rows, &error));
  REQUIRE(rows.size() == 3);
  CHECK(rows[0].pose.rx() == Approx(-5 * kDeg));
  CHECK(rows[0].pose.ry() == Approx(30 * kDeg));
  CHECK(rows[0].pose.rz() == Approx(10 * kDeg));
  facetrack::ReferenceToFirstFrame(&rows);
  CHECK(rows[0].pose.ry() == Approx(0.0).margin(1e-12));
  CHECK(rows[1].pose.ry() == Approx(5 * kDeg));
  CHECK(rows[1].pose.rz() == Approx(2 * kDeg));
  CHECK(rows[2].pose.rx() == Approx(5 * kDeg));
  std::ofstream(path) << "skip\n1 2 3\n";
  CHECK_FALSE(facetrack::ReadBostonGroundTruth(path, signs, &rows, &error));
  CHECK(error.find("facetrack_test_bu.dat:2") != std::string::npos);
}

TEST_CASE("Aligning at the first tracked frame removes a constant placement error", "[tools][eval]") {
  const auto truth = Series(30, 0.0, 0.0);
  auto tracked = Series(30, 2.0, -4.0);  // 2 degrees and -4 px off throughout...
  tracked[0].success = false;             // ...and not tracked in frame 1.
  tracked[20].pose.params[1] += 1.0 * kDeg;  // One frame with an extra degree.
  facetrack::AlignToTruthAtFirstFrame(truth, &tracked);
  const facetrack::SequenceErrors e = facetrack::Evaluate("a", tracked, truth);
  CHECK(e.lost_frames == 1);
  CHECK(e.rms[0] == Approx(0.0).margin(1e-9));
  CHECK(e.rms[4] == Approx(0.0).margin(1e-9));
  CHECK(e.rms[1] == Approx(std::sqrt(1.0 / 29.0)));
}

TEST_CASE("A truncated CSV row is an error naming the line", "[tools][eval]") {
  const std::string path = "/tmp/facetrack_test_trunc.csv";
  std::ofstream(path) << "frame,face_id,timestamp,confidence,success,p_scale,p_rx,p_ry,p_rz,p_tx,p_ty\n"
                      << "1,0,0,1,1,150,0,0,0,320,240\n2,0,0.04,1,1,150,0\n";
  std::vector<facetrack::TrackingRow> rows;
  std::string error;
  CHECK_FALSE(facetrack::ReadTrackingCsv(path, facetrack::TrackedAnimationUnits(), &rows, &error));
  CHECK(error.find("facetrack_test_trunc.csv:3") != std::string::npos);
  std::ofstream(path) << "a,b\n1,2\n";
  CHECK_FALSE(facetrack::ReadTrackingCsv(path, facetrack::TrackedAnimationUnits(), &rows, &error));
  CHECK(error.find("no column 'frame'") != std::string::npos);
}

TEST_CASE("The CSV's OpenFace pose columns: millimetres and OpenFace's angles in the camera frame", "[tools][csv]") {
  facetrack::TrackingRow row;
  row.success = true;
  row.pose = facetrack::Pose(0.1, 0.2, -0.3, 100.0, 420.0, 290.0);
  facetrack::SetCameraPose(facetrack::Camera::Pinhole(500.0, 500.0, 320.0, 240.0), &row);
  // 1 unit right and 0.5 below the optical axis, 5 units away; 105 mm a unit.
  CHECK(row.pose_t_mm.isApprox(Eigen::Vector3d(105.0, 52.5, 525.0)));
  CHECK(row.pose_r_rad.isApprox(Eigen::Vector3d(0.1, -0.2, 0.3), 1e-12));
  const std::string path = "/tmp/facetrack_test_openface.csv";
  std::string error;
  facetrack::TrackingCsvWriter csv(path, {}, false, true);
  REQUIRE(csv.Open(&error));
  csv.Write(row);
  REQUIRE(csv.Close(&error));
  facetrack::CsvTable table;
  REQUIRE(facetrack::ReadCsv(path, &table, &error));
  REQUIRE(table.Column("pose_Tz") >= 0);
  REQUIRE(table.Column("pose_Ry") >= 0);
  CHECK(std::stod(table.rows[0][table.Column("pose_Tz")]) == Approx(525.0));
  CHECK(std::stod(table.rows[0][table.Column("pose_Ry")]) == Approx(-0.2));
  std::remove(path.c_str());
}
