#include <facetrack/test/catch.h>  // First: see the header.

#include <facetrack/tools/common/landmarks_io.h>

#include <fstream>

using Catch::Matchers::Contains;

namespace {

std::string Faces() { return std::string(FACETRACK_TEST_DATA_DIR) + "/faces/"; }

std::string WriteTemp(const std::string& name, const std::string& text) {
  const std::string path = "/tmp/facetrack_test_" + name;
  std::ofstream(path) << text;
  return path;
}

}  // namespace

TEST_CASE("iBUG .pts and menpo .ljson landmarks are read as (x, y) pixels", "[tools]") {
  std::vector<Eigen::Vector2d> pts;
  std::string error;
  REQUIRE(facetrack::ReadLandmarks(Faces() + "menpo_einstein.pts", &pts, &error));
  REQUIRE(pts.size() == 68);
  CHECK(pts[0].x() == Approx(357.417253));
  CHECK(pts[0].y() == Approx(308.455774));
  REQUIRE(facetrack::ReadLandmarks(Faces() + "menpo_lenna.ljson", &pts, &error));
  REQUIRE(pts.size() == 68);
  // menpo stores [y, x]: the outer eye corners lie at one height, far apart in x.
  CHECK(pts[36].x() == Approx(254.323764));
  CHECK(pts[36].y() == Approx(266.266348));
  CHECK(std::abs(pts[36].y() - pts[45].y()) < 5.0);
  CHECK(pts[45].x() - pts[36].x() > 80.0);
  CHECK(facetrack::FindLandmarkFile(Faces() + "menpo_lenna.png") == Faces() + "menpo_lenna.ljson");
  CHECK(facetrack::FindLandmarkFile(Faces() + "audrey.jpg").empty());
}

TEST_CASE("Malformed landmark files are errors naming the file", "[tools]") {
  std::vector<Eigen::Vector2d> pts;
  std::string error;
  CHECK_FALSE(facetrack::ReadLandmarks(WriteTemp("a.pts", "version: 1\nn_points: 2\n{\n1 2\n3 x\n}\n"), &pts, &error));
  CHECK_THAT(error, Contains("facetrack_test_a.pts:5") && Contains("expected 'x y'"));
  CHECK_FALSE(facetrack::ReadLandmarks(WriteTemp("b.pts", "version: 1\nn_points: 3\n{\n1 2\n3 4\n}\n"), &pts, &error));
  CHECK_THAT(error, Contains("n_points says 3 but 2"));
  CHECK_FALSE(facetrack::ReadLandmarks(WriteTemp("c.pts", "version: 1\nn_points: 2\n{\n1 2\n"), &pts, &error));
  CHECK_THAT(error, Contains("truncated"));
  CHECK_FALSE(facetrack::ReadLandmarks(WriteTemp("d.ljson", "{\"points\": [[1, 2], [3"), &pts, &error));
  CHECK_THAT(error, Contains("not closed"));
  CHECK_FALSE(facetrack::ReadLandmarks(WriteTemp("e.ljson", "{\"points\": [[1, 2], [3, null]]}"), &pts, &error));
  CHECK_THAT(error, Contains("null"));
  CHECK_FALSE(facetrack::ReadLandmarks("/nonexistent.pts", &pts, &error));
  CHECK_THAT(error, Contains("/nonexistent.pts: cannot open"));
  CHECK_FALSE(facetrack::ReadLandmarks(WriteTemp("f.txt", "1 2"), &pts, &error));
  CHECK_THAT(error, Contains("unknown landmark format"));
}
