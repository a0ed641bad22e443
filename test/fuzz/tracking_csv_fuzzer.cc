// libFuzzer target: the CSV reader and the tracking-row parser on any bytes
// return true or false with a message naming the source, and never crash.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <sstream>
#include <string>
#include <vector>

#include <facetrack/tools/common/csv.h>

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  std::istringstream in(std::string(reinterpret_cast<const char*>(data), size));
  facetrack::CsvTable table;
  std::string error;
  if (!facetrack::ParseCsv(in, "fuzz.csv", &table, &error)) {
    if (error.rfind("fuzz.csv", 0) != 0) std::abort();
    return 0;
  }
  for (const auto& row : table.rows) {
    if (row.size() != table.header.size()) std::abort();
  }
  std::vector<facetrack::TrackingRow> rows;
  if (!facetrack::TrackingRowsFromTable(table, "fuzz.csv", facetrack::TrackedAnimationUnits(), &rows, &error)) {
    if (error.rfind("fuzz.csv", 0) != 0) std::abort();
  } else if (rows.size() != table.rows.size()) {
    std::abort();
  }
  return 0;
}
