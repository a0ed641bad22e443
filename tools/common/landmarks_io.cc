#include <facetrack/tools/common/landmarks_io.h>

#include <cctype>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

namespace facetrack {
namespace {

bool ReadPts(const std::string& path, std::istream& in, std::vector<Eigen::Vector2d>* points, std::string* error) {
  std::string line;
  int line_number = 0;
  int expected = -1;
  bool inside = false, closed = false;
  while (std::getline(in, line)) {
    ++line_number;
    std::istringstream row(line);
    std::string first;
    if (!(row >> first)) continue;
    if (!inside) {
      if (first == "n_points:") {
        if (!(row >> expected) || expected <= 0) {
          *error = path + ":" + std::to_string(line_number) + ": bad n_points";
          return false;
        }
      } else if (first == "{") {
        inside = true;
      }
      continue;
    }
    if (first == "}") {
      closed = true;
      break;
    }
    std::istringstream xy(line);
    double x = 0.0, y = 0.0;
    std::string rest;
    if (!(xy >> x >> y) || (xy >> rest)) {
      *error = path + ":" + std::to_string(line_number) + ": expected 'x y', found '" + line + "'";
      return false;
    }
    points->emplace_back(x, y);
  }
  if (!closed) {
    *error = path + ": no '{' ... '}' block of points (truncated or not a .pts file)";
    return false;
  }
  if (expected >= 0 && static_cast<int>(points->size()) != expected) {
    *error = path + ": n_points says " + std::to_string(expected) + " but " + std::to_string(points->size()) +
             " points follow";
    return false;
  }
  return true;
}

// The numbers of the array following "points" in a menpo .ljson file.
bool ReadLjson(const std::string& path, const std::string& text, std::vector<Eigen::Vector2d>* points,
               std::string* error) {
  const size_t key = text.find("\"points\"");
  if (key == std::string::npos) {
    *error = path + ": no \"points\" array (not a menpo .ljson file)";
    return false;
  }
  size_t i = text.find('[', key);
  if (i == std::string::npos) {
    *error = path + ": \"points\" is not followed by an array";
    return false;
  }
  int depth = 0;
  std::vector<double> row;
  for (; i < text.size(); ++i) {
    const char c = text[i];
    if (c == '[') {
      ++depth;
      row.clear();
    } else if (c == ']') {
      if (depth == 2) {
        if (row.size() != 2) {
          *error = path + ": a point of \"points\" has " + std::to_string(row.size()) + " numbers, not 2";
          return false;
        }
        points->emplace_back(row[1], row[0]);  // menpo stores [y, x].
      }
      if (--depth == 0) return true;
    } else if (c == '-' || c == '+' || c == '.' || std::isdigit(static_cast<unsigned char>(c))) {
      char* end = nullptr;
      const double v = std::strtod(text.c_str() + i, &end);
      if (end == text.c_str() + i) {
        *error = path + ": bad number in \"points\"";
        return false;
      }
      row.push_back(v);
      i = static_cast<size_t>(end - text.c_str()) - 1;
    } else if (c == 'n' && text.compare(i, 4, "null") == 0) {
      *error = path + ": a point of \"points\" is null (missing landmark)";
      return false;
    }
  }
  *error = path + ": the \"points\" array is not closed (truncated file)";
  return false;
}

}  // namespace

bool ReadLandmarks(const std::string& path, std::vector<Eigen::Vector2d>* points, std::string* error) {
  points->clear();
  std::ifstream in(path);
  if (!in || std::filesystem::is_directory(path)) {
    *error = path + ": cannot open the landmark file";
    return false;
  }
  const std::string ext = std::filesystem::path(path).extension().string();
  if (ext == ".pts") return ReadPts(path, in, points, error);
  if (ext == ".ljson") {
    std::stringstream buffer;
    buffer << in.rdbuf();
    return ReadLjson(path, buffer.str(), points, error);
  }
  *error = path + ": unknown landmark format '" + ext + "' (use .pts or .ljson)";
  return false;
}

std::string FindLandmarkFile(const std::string& image_path) {
  for (const char* ext : {".pts", ".ljson"}) {
    std::filesystem::path p(image_path);
    p.replace_extension(ext);
    if (std::filesystem::is_regular_file(p)) return p.string();
  }
  return "";
}

}  // namespace facetrack
