#pragma once

#include <string>

#include <facetrack/core/data_dir.h>

namespace facetrack {

// The tools' --data_dir flag (defined once, in data_flags.cc), resolved with
// ResolveDataDir() against the build's default (../shared/data beside the
// repository). false with a message that says where it looked.
bool DataPathsFromFlags(DataPaths* paths, std::string* error);

}  // namespace facetrack
