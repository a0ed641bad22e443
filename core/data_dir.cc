#include <facetrack/core/data_dir.h>

#include <glog/logging.h>

#include <filesystem>

namespace facetrack {

bool ResolveDataDir(const std::string& data_dir, const std::string& default_dir, DataPaths* paths, std::string* error) {
  CHECK(paths != nullptr);
  CHECK(error != nullptr);
  namespace fs = std::filesystem;
  const std::string chosen = data_dir.empty() ? default_dir : data_dir;
  const std::string origin = data_dir.empty() ? "the default data folder" : "the data folder given";
  std::error_code ec;
  const fs::path root = fs::absolute(fs::path(chosen), ec).lexically_normal();
  paths->root = root.string();
  paths->model = (root / "models" / "candide3.wfm").string();
  paths->videos = (root / "videos").string();
  paths->faces = (root / "faces").string();
  const std::string help = std::string(" Download candide3.wfm (CANDIDE-3.1.6) from ") + kCandideDownloadUrl +
                           ", put it in <data folder>/models/ and pass that folder with --data_dir.";
  if (chosen.empty() || !fs::is_directory(root, ec)) {
    *error = origin + " '" + (chosen.empty() ? std::string("(none)") : paths->root) + "' does not exist." + help;
    return false;
  }
  if (!fs::is_regular_file(paths->model, ec)) {
    *error = "the CANDIDE-3 model was not found: looked for '" + paths->model + "' in " + origin + "." + help;
    return false;
  }
  return true;
}

}  // namespace facetrack
