#pragma once

#include <string>

namespace facetrack {

// Where the CANDIDE-3 model is downloaded from, for error messages and the README.
inline constexpr char kCandideDownloadUrl[] = "http://www.icg.isy.liu.se/candide/";

// The data folder layout (see ../shared/data/README.md).
struct DataPaths {
  std::string root;    // The data folder itself.
  std::string model;   // root/models/candide3.wfm
  std::string videos;  // root/videos
  std::string faces;   // root/faces
};

// The one place that turns a data folder into paths. `data_dir` is the
// caller's choice (the tools' --data_dir flag); when empty, `default_dir` is
// used (the tools pass the build's FACETRACK_DEFAULT_DATA_DIR, ../shared/data
// next to the repository). Returns false when the folder or the model file in
// it is missing, with a message that says where it looked and where CANDIDE-3
// is downloaded from.
bool ResolveDataDir(const std::string& data_dir, const std::string& default_dir, DataPaths* paths, std::string* error);

}  // namespace facetrack
