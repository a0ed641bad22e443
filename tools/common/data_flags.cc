#include <facetrack/tools/common/data_flags.h>

#include <gflags/gflags.h>

DEFINE_string(data_dir, "",
              "Data folder with models/candide3.wfm, videos/ and faces/. Empty: " FACETRACK_DEFAULT_DATA_DIR);

namespace facetrack {

bool DataPathsFromFlags(DataPaths* paths, std::string* error) {
  return ResolveDataDir(FLAGS_data_dir, FACETRACK_DEFAULT_DATA_DIR, paths, error);
}

}  // namespace facetrack
