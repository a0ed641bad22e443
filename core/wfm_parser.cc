#include <facetrack/core/wfm_parser.h>

#include <glog/logging.h>

#include <charconv>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <vector>

namespace facetrack {
namespace {

constexpr char kVertexList[] = "VERTEX LIST:";
constexpr char kFaceList[] = "FACE LIST:";
constexpr char kAnimationUnits[] = "ANIMATION UNITS LIST:";
constexpr char kShapeUnits[] = "SHAPE UNITS LIST:";
constexpr char kAnimationParameters[] = "ANIMATION PARAMETERS:";
constexpr char kShapeParameters[] = "SHAPE PARAMETERS:";
constexpr char kTexture[] = "TEXTURE:";
constexpr char kGlobalMotion[] = "GLOBAL MOTION:";
constexpr char kEndOfFile[] = "END OF FILE";
// A count above this is taken as corrupt rather than allocated.
constexpr long kMaxCount = 1000000;

// "VERTEX LIST:" -> "VERTEX LIST", for messages.
std::string SectionName(const std::string& marker) {
  return !marker.empty() && marker.back() == ':' ? marker.substr(0, marker.size() - 1) : marker;
}

std::string Trim(const std::string& s) {
  const size_t begin = s.find_first_not_of(" \t\r\n");
  if (begin == std::string::npos) return "";
  const size_t end = s.find_last_not_of(" \t\r\n");
  return s.substr(begin, end - begin + 1);
}

// "# VERTEX LIST:" -> "VERTEX LIST:"; "" when the line is not a comment.
std::string CommentText(const std::string& line) {
  if (line.empty() || line[0] != '#') return "";
  return Trim(line.substr(1));
}

bool IsMarker(const std::string& comment) {
  for (const char* m : {kVertexList, kFaceList, kAnimationUnits, kShapeUnits, kAnimationParameters, kShapeParameters,
                        kTexture, kGlobalMotion, kEndOfFile}) {
    if (comment == m) return true;
  }
  return false;
}

// A line-by-line reader over the whole file with error reporting.
class WfmReader {
 public:
  WfmReader(std::istream& in, std::string source) : source_(std::move(source)) {
    std::string line;
    while (std::getline(in, line)) lines_.push_back(Trim(line));
  }

  bool Fail(int line_number, const std::string& what) {
    std::ostringstream out;
    out << source_ << ":" << line_number << ": " << what;
    error_ = out.str();
    return false;
  }
  const std::string& error() const { return error_; }
  // 1-based number of the line last returned, or of the end of file.
  int line_number() const { return static_cast<int>(pos_); }
  bool AtEnd() const { return pos_ >= lines_.size(); }
  int end_line() const { return static_cast<int>(lines_.size()); }

  // Skips blank lines and comments up to the marker `marker`; fails on any
  // data line or other marker in between.
  bool ExpectMarker(const char* marker) {
    while (pos_ < lines_.size()) {
      const std::string& line = lines_[pos_++];
      if (line.empty()) continue;
      const std::string comment = CommentText(line);
      if (comment == marker) return true;
      if (line[0] != '#') {
        return Fail(line_number(), "expected the section '# " + std::string(marker) + "', found data '" + line + "'");
      }
      if (IsMarker(comment)) {
        return Fail(line_number(), "expected the section '# " + std::string(marker) + "', found '" + line + "'");
      }
    }
    return Fail(end_line(),
                "file ends before the section '# " + std::string(marker) + "' (missing section or truncated file)");
  }

  // Next data line (not blank, not a comment). Comments seen on the way are
  // appended to *comments when it is given. Stops with an error at a section
  // marker or the end of the file; `what` names the expected row.
  bool NextData(const std::string& what, std::string* data, std::vector<std::string>* comments = nullptr) {
    while (pos_ < lines_.size()) {
      const std::string& line = lines_[pos_++];
      if (line.empty()) continue;
      if (line[0] == '#') {
        const std::string comment = CommentText(line);
        if (IsMarker(comment)) {
          return Fail(line_number(),
                      "expected " + what + ", found the section '" + line + "' (a count disagrees with the rows)");
        }
        if (comments) comments->push_back(comment);
        continue;
      }
      *data = line;
      return true;
    }
    return Fail(end_line(), "file ends where " + what + " was expected (truncated file)");
  }

  // After a section's rows: only comments and blank lines may follow before the next marker.
  // `next` is the marker expected after the section, named when it is missing.
  bool ExpectNoMoreRows(const std::string& section, long count, const char* next) {
    size_t p = pos_;
    while (p < lines_.size()) {
      const std::string& line = lines_[p];
      if (!line.empty() && line[0] != '#') {
        std::ostringstream out;
        out << "more rows in " << SectionName(section) << " than its count " << count << ", or the section '# " << next
            << "' is missing: '" << line << "'";
        return Fail(static_cast<int>(p + 1), out.str());
      }
      if (IsMarker(CommentText(line))) return true;
      ++p;
    }
    return true;
  }

  // Splits a data line into exactly n numbers.
  bool Numbers(const std::string& line, size_t n, const std::string& what, std::vector<double>* values) {
    values->clear();
    std::istringstream tokens(line);
    std::string token;
    while (tokens >> token) {
      double v = 0.0;
      const char* first = token.data();
      const char* last = token.data() + token.size();
      if (*first == '+') ++first;
      const auto [ptr, ec] = std::from_chars(first, last, v);
      if (ec != std::errc() || ptr != last || !std::isfinite(v)) {
        return Fail(line_number(), "'" + token + "' is not a number in " + what);
      }
      values->push_back(v);
    }
    if (values->size() != n) {
      std::ostringstream out;
      out << what << " needs " << n << " numbers, found " << values->size() << ": '" << line << "'";
      if (line_number() == end_line()) out << " (the file ends on this line: truncated file)";
      return Fail(line_number(), out.str());
    }
    return true;
  }

  bool Integer(double v, const std::string& what, long lo, long hi, long* out) {
    // The range first: casting a double beyond long's range is undefined.
    if (!(v >= static_cast<double>(lo) && v <= static_cast<double>(hi)) || v != std::floor(v)) {
      std::ostringstream msg;
      msg << what << " " << v << " is out of range [" << lo << ", " << hi << "]";
      return Fail(line_number(), msg.str());
    }
    *out = static_cast<long>(v);
    return true;
  }

  bool Count(const std::string& section, long* count, std::vector<std::string>* comments = nullptr) {
    std::string line;
    std::vector<double> v;
    const std::string what = "the row count of " + SectionName(section);
    return NextData(what, &line, comments) && Numbers(line, 1, what, &v) && Integer(v[0], what, 0, kMaxCount, count);
  }

 private:
  std::string source_;
  std::vector<std::string> lines_;
  size_t pos_ = 0;
  std::string error_;
};

bool ReadUnits(WfmReader* r, const char* section, const char* next, int num_vertices,
               std::vector<DeformationUnit>* units) {
  long count = 0;
  if (!r->ExpectMarker(section) || !r->Count(section, &count)) return false;
  units->clear();
  std::vector<double> v;
  for (long u = 0; u < count; ++u) {
    std::vector<std::string> comments;
    long rows = 0;
    const std::string what = SectionName(section) + " unit " + std::to_string(u);
    if (!r->Count(what, &rows, &comments)) return false;
    DeformationUnit unit;
    if (comments.empty() || comments.front().empty()) {
      return r->Fail(r->line_number(), what + " has no '# name' line before its vertex count");
    }
    unit.name = comments.front();
    unit.column_name = NormalizeUnitName(unit.name);
    for (long k = 0; k < rows; ++k) {
      std::string line;
      long vertex = 0;
      if (!r->NextData("a 'vertex dx dy dz' row of '" + unit.name + "'", &line) ||
          !r->Numbers(line, 4, "a row of '" + unit.name + "'", &v) ||
          !r->Integer(v[0], "vertex index of '" + unit.name + "'", 0, num_vertices - 1, &vertex)) {
        return false;
      }
      unit.displacements.emplace_back(static_cast<int>(vertex), Eigen::Vector3d(v[1], v[2], v[3]));
    }
    units->push_back(std::move(unit));
  }
  // Comments (such as "FAPs not implemented") may follow; data may not.
  return r->ExpectNoMoreRows(section, count, next);
}

bool ReadParameters(WfmReader* r, const char* section, const char* next, int num_units,
                    std::vector<std::pair<int, double>>* params) {
  long count = 0;
  if (!r->ExpectMarker(section) || !r->Count(section, &count)) return false;
  params->clear();
  std::vector<double> v;
  for (long k = 0; k < count; ++k) {
    std::string line;
    long unit = 0;
    if (!r->NextData("an 'index value' row of " + SectionName(section), &line) ||
        !r->Numbers(line, 2, "a row of " + SectionName(section), &v) ||
        !r->Integer(v[0], "unit index in " + SectionName(section), 0, num_units - 1, &unit)) {
      return false;
    }
    params->emplace_back(static_cast<int>(unit), v[1]);
  }
  return r->ExpectNoMoreRows(section, count, next);
}

}  // namespace

bool ParseWfm(std::istream& in, const std::string& source_name, CandideModel* model, std::string* error) {
  CHECK(model != nullptr);
  CHECK(error != nullptr);
  WfmReader r(in, source_name);
  auto fail = [&]() {
    *error = r.error();
    return false;
  };
  if (r.AtEnd()) {
    *error = source_name + ":1: the file is empty";
    return false;
  }
  std::vector<double> v;
  std::string line;

  long num_vertices = 0;
  if (!r.ExpectMarker(kVertexList) || !r.Count(kVertexList, &num_vertices)) return fail();
  if (num_vertices < 3) {
    r.Fail(r.line_number(), "a model needs at least 3 vertices, the count is " + std::to_string(num_vertices));
    return fail();
  }
  model->vertices.resize(3, num_vertices);
  for (long i = 0; i < num_vertices; ++i) {
    if (!r.NextData("an 'x y z' row of VERTEX LIST", &line) || !r.Numbers(line, 3, "a vertex row", &v)) return fail();
    model->vertices.col(i) = Eigen::Vector3d(v[0], v[1], v[2]);
  }
  if (!r.ExpectNoMoreRows(kVertexList, num_vertices, kFaceList)) return fail();

  long num_triangles = 0;
  if (!r.ExpectMarker(kFaceList) || !r.Count(kFaceList, &num_triangles)) return fail();
  model->triangles.clear();
  for (long t = 0; t < num_triangles; ++t) {
    Eigen::Vector3i tri;
    if (!r.NextData("an 'i j k' row of FACE LIST", &line) || !r.Numbers(line, 3, "a triangle row", &v)) return fail();
    for (int k = 0; k < 3; ++k) {
      long index = 0;
      if (!r.Integer(v[k], "triangle vertex index", 0, num_vertices - 1, &index)) return fail();
      tri[k] = static_cast<int>(index);
    }
    model->triangles.push_back(tri);
  }
  if (!r.ExpectNoMoreRows(kFaceList, num_triangles, kAnimationUnits)) return fail();

  const int nv = static_cast<int>(num_vertices);
  if (!ReadUnits(&r, kAnimationUnits, kShapeUnits, nv, &model->animation_units)) return fail();
  if (!ReadUnits(&r, kShapeUnits, kAnimationParameters, nv, &model->shape_units)) return fail();
  if (!ReadParameters(&r, kAnimationParameters, kShapeParameters, static_cast<int>(model->animation_units.size()),
                      &model->animation_parameters)) {
    return fail();
  }
  if (!ReadParameters(&r, kShapeParameters, kTexture, static_cast<int>(model->shape_units.size()),
                      &model->shape_parameters)) {
    return fail();
  }

  // TEXTURE: a count and that many rows, which facetrack does not use.
  long texture_rows = 0;
  if (!r.ExpectMarker(kTexture) || !r.Count(kTexture, &texture_rows)) return fail();
  for (long k = 0; k < texture_rows; ++k) {
    if (!r.NextData("a row of TEXTURE", &line)) return fail();
  }
  if (!r.ExpectNoMoreRows(kTexture, texture_rows, kGlobalMotion)) return fail();

  if (!r.ExpectMarker(kGlobalMotion)) return fail();
  Eigen::Vector3d* rows[3] = {&model->global_rotation, &model->global_scale, &model->global_translation};
  const char* names[3] = {"the rotation row of GLOBAL MOTION", "the scale row of GLOBAL MOTION",
                          "the translation row of GLOBAL MOTION"};
  for (int k = 0; k < 3; ++k) {
    if (!r.NextData(names[k], &line) || !r.Numbers(line, 3, names[k], &v)) return fail();
    *rows[k] = Eigen::Vector3d(v[0], v[1], v[2]);
  }
  if (!r.ExpectNoMoreRows(kGlobalMotion, 3, kEndOfFile)) return fail();
  if (!r.ExpectMarker(kEndOfFile)) return fail();
  return true;
}

bool LoadWfm(const std::string& path, CandideModel* model, std::string* error) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) {
    *error = path + ": is a folder, not a model file";
    return false;
  }
  std::ifstream in(path);
  if (!in) {
    *error = path + ": cannot open the model file";
    return false;
  }
  return ParseWfm(in, path, model, error);
}

}  // namespace facetrack
