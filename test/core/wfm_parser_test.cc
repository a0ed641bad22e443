#include <facetrack/test/catch.h>  // First: see the header.

#include <facetrack/core/wfm_parser.h>

#include <fstream>
#include <sstream>
#include <string>

#include <facetrack/test/core/test_data.h>

namespace {

std::string ModelText() {
  std::ifstream in(facetrack::test::ModelPath());
  std::stringstream buffer;
  buffer << in.rdbuf();
  return buffer.str();
}

// Replaces the first occurrence of `from` (which must exist) with `to`.
std::string Replace(std::string text, const std::string& from, const std::string& to) {
  const size_t at = text.find(from);
  REQUIRE(at != std::string::npos);
  return text.replace(at, from.size(), to);
}

// Parses `text` as "bad.wfm"; returns the error, or "" when it parsed.
std::string ParseError(const std::string& text) {
  std::istringstream in(text);
  facetrack::CandideModel model;
  std::string error;
  const bool ok = facetrack::ParseWfm(in, "bad.wfm", &model, &error);
  if (ok) return "";
  CHECK(!error.empty());
  return error;
}

// 1-based line number of the first line that starts with `prefix`.
int LineOf(const std::string& text, const std::string& prefix) {
  std::istringstream in(text);
  std::string line;
  for (int n = 1; std::getline(in, line); ++n) {
    if (line.rfind(prefix, 0) == 0) return n;
  }
  FAIL("no line starts with " << prefix);
  return -1;
}

}  // namespace

using Catch::Matchers::Contains;
using Catch::Matchers::StartsWith;

TEST_CASE("The unmodified model text parses", "[core][parser]") { CHECK(ParseError(ModelText()).empty()); }

TEST_CASE("An empty file is an error naming the file", "[core][parser]") {
  CHECK_THAT(ParseError(""), StartsWith("bad.wfm:1:") && Contains("empty"));
}

TEST_CASE("A truncated file is an error at its end", "[core][parser]") {
  const std::string text = ModelText();
  const std::string cut = text.substr(0, text.size() / 2);
  const int lines = static_cast<int>(std::count(cut.begin(), cut.end(), '\n')) + 1;
  CHECK_THAT(ParseError(cut), StartsWith("bad.wfm:" + std::to_string(lines) + ":") && Contains("truncated"));
  // Cut after the last section: the END OF FILE marker is missing.
  const std::string no_end = text.substr(0, text.find("# END OF FILE"));
  CHECK_THAT(ParseError(no_end), Contains("END OF FILE"));
}

TEST_CASE("A missing section is an error naming it", "[core][parser]") {
  const std::string text = Replace(ModelText(), "# FACE LIST:", "# (face list removed)");
  // The rows of the face list are then extra vertex rows.
  const std::string error = ParseError(text);
  CHECK_THAT(error, StartsWith("bad.wfm:") && Contains("VERTEX LIST"));
  const std::string no_shape = Replace(ModelText(), "# SHAPE UNITS LIST:", "# SHAPE UNITS:");
  CHECK_THAT(ParseError(no_shape), Contains("SHAPE UNITS LIST"));
}

TEST_CASE("A count that disagrees with the rows is an error at the line where they part", "[core][parser]") {
  const std::string text = ModelText();
  // 114 vertices announced, 113 given: the face list's marker comes too early.
  const std::string more = Replace(text, "# VERTEX LIST:\n113", "# VERTEX LIST:\n114");
  CHECK_THAT(ParseError(more), StartsWith("bad.wfm:" + std::to_string(LineOf(text, "# FACE LIST:")) + ":") &&
                                   Contains("count disagrees"));
  // 112 announced: the 113th row is one too many.
  const std::string fewer = Replace(text, "# VERTEX LIST:\n113", "# VERTEX LIST:\n112");
  const int last_vertex_line = LineOf(text, "# FACE LIST:") - 2;  // A blank line precedes the marker.
  CHECK_THAT(ParseError(fewer), StartsWith("bad.wfm:" + std::to_string(last_vertex_line) + ":") &&
                                    Contains("more rows in VERTEX LIST than its count 112"));
  // A unit with one row fewer than its count.
  const std::string unit =
      Replace(text, "# AUV0   Upper lip raiser (AU10)\n10\n", "# AUV0   Upper lip raiser (AU10)\n11\n");
  CHECK_THAT(ParseError(unit), Contains("Upper lip raiser"));
}

TEST_CASE("An index out of range is an error naming the line", "[core][parser]") {
  const std::string text = ModelText();
  const int face_line = LineOf(text, "# FACE LIST:") + 2;
  CHECK_THAT(ParseError(Replace(text, "# FACE LIST:\n184\n0   11  1", "# FACE LIST:\n184\n0   11  113")),
             StartsWith("bad.wfm:" + std::to_string(face_line) + ":") && Contains("triangle vertex index 113"));
  CHECK_THAT(ParseError(Replace(text, "# FACE LIST:\n184\n0   11  1", "# FACE LIST:\n184\n0   -1  1")),
             Contains("out of range"));
  CHECK_THAT(ParseError(Replace(text, "# FAP31 raise_l_i_eyebrow\n# ENS\n1\n17 0 1 0",
                                "# FAP31 raise_l_i_eyebrow\n# ENS\n1\n170 0 1 0")),
             Contains("vertex index of 'FAP31 raise_l_i_eyebrow' 170"));
  CHECK_THAT(ParseError(Replace(text, "# VERTEX LIST:\n113", "# VERTEX LIST:\n1.5")), Contains("out of range"));
  // Beyond what a long holds (found by test/fuzz: the cast was undefined).
  CHECK_THAT(ParseError(Replace(text, "# VERTEX LIST:\n113", "# VERTEX LIST:\n2.2e120")), Contains("out of range"));
  CHECK_THAT(ParseError(Replace(text, "# FACE LIST:\n184\n0   11  1", "# FACE LIST:\n184\n0   -9e99  1")),
             Contains("out of range"));
}

TEST_CASE("A non-number is an error naming the token and the line", "[core][parser]") {
  const std::string text = ModelText();
  const int first_vertex_line = LineOf(text, "# VERTEX LIST:") + 2;
  CHECK_THAT(ParseError(Replace(text, "0.000000    1.061000    -0.371000", "0.000000    1.06x    -0.371000")),
             StartsWith("bad.wfm:" + std::to_string(first_vertex_line) + ":") && Contains("'1.06x' is not a number"));
  CHECK_THAT(ParseError(Replace(text, "0.000000    1.061000    -0.371000", "0.000000    1.061000")),
             Contains("needs 3 numbers, found 2"));
  CHECK_THAT(ParseError(Replace(text, "0.000000    1.061000    -0.371000", "0 nan 0")), Contains("'nan'"));
  CHECK_THAT(ParseError(Replace(text, "# VERTEX LIST:\n113", "# VERTEX LIST:\nmany")), Contains("not a number"));
}

TEST_CASE("Arbitrary bytes never crash the parser", "[core][parser]") {
  // Every prefix length at a coarse stride, and a file of binary noise.
  const std::string text = ModelText();
  for (size_t n = 0; n < text.size(); n += 997) CHECK_FALSE(ParseError(text.substr(0, n)).empty());
  std::string noise(4096, '\0');
  for (size_t i = 0; i < noise.size(); ++i) noise[i] = static_cast<char>((i * 2654435761u) >> 13);
  CHECK_FALSE(ParseError(noise).empty());
}

TEST_CASE("LoadWfm names a missing file and a folder", "[core][parser]") {
  facetrack::CandideModel model;
  std::string error;
  CHECK_FALSE(facetrack::LoadWfm("/nonexistent/candide3.wfm", &model, &error));
  CHECK_THAT(error, Contains("/nonexistent/candide3.wfm") && Contains("cannot open"));
  CHECK_FALSE(facetrack::LoadWfm("/tmp", &model, &error));
  CHECK_THAT(error, Contains("is a folder"));
}
