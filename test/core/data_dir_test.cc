#include <facetrack/test/catch.h>  // First: see the header.

#include <facetrack/core/data_dir.h>

#include <filesystem>

using Catch::Matchers::Contains;

TEST_CASE("ResolveDataDir finds the model in the shared data folder", "[core]") {
  facetrack::DataPaths paths;
  std::string error;
  REQUIRE(facetrack::ResolveDataDir("", FACETRACK_TEST_DATA_DIR, &paths, &error));
  CHECK(std::filesystem::is_regular_file(paths.model));
  CHECK(std::filesystem::is_directory(paths.videos));
  // An explicit folder wins over the default.
  REQUIRE(facetrack::ResolveDataDir(FACETRACK_TEST_DATA_DIR, "/nonexistent", &paths, &error));
}

TEST_CASE("ResolveDataDir says where it looked and where CANDIDE-3 comes from", "[core]") {
  facetrack::DataPaths paths;
  std::string error;
  CHECK_FALSE(facetrack::ResolveDataDir("/nonexistent/data", FACETRACK_TEST_DATA_DIR, &paths, &error));
  CHECK_THAT(error, Contains("/nonexistent/data") && Contains(facetrack::kCandideDownloadUrl));
  // A folder that exists but holds no model.
  const std::string empty = (std::filesystem::temp_directory_path() / "facetrack_empty_data").string();
  std::filesystem::create_directories(empty);
  CHECK_FALSE(facetrack::ResolveDataDir(empty, "", &paths, &error));
  CHECK_THAT(error, Contains(empty + "/models/candide3.wfm") && Contains(facetrack::kCandideDownloadUrl));
}
