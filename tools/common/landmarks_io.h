#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

namespace facetrack {

// Reads a landmark file: iBUG `.pts` ("x y" rows between `{` and `}`) or
// menpo `.ljson` (JSON, groups -> * -> landmarks -> points, each [y, x]).
// Returns pixel positions (x right, y down). false with a message naming the
// file (and the line for .pts) on anything malformed.
bool ReadLandmarks(const std::string& path, std::vector<Eigen::Vector2d>* points, std::string* error);

// The landmark file beside an image: same name with .pts or .ljson, or "".
std::string FindLandmarkFile(const std::string& image_path);

}  // namespace facetrack
