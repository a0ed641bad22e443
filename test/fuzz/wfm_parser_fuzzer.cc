// libFuzzer target: ParseWfm on any bytes returns true or false with a
// message, never crashes, reads out of bounds or overflows (ASan, UBSan).
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <sstream>
#include <string>

#include <facetrack/core/wfm_parser.h>

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  std::istringstream in(std::string(reinterpret_cast<const char*>(data), size));
  facetrack::CandideModel model;
  std::string error;
  if (facetrack::ParseWfm(in, "fuzz.wfm", &model, &error)) {
    // A model that parsed is usable: every index in range.
    for (const auto& t : model.triangles) {
      for (int k = 0; k < 3; ++k) {
        if (t[k] < 0 || t[k] >= model.NumVertices()) std::abort();
      }
    }
  } else if (error.rfind("fuzz.wfm:", 0) != 0) {
    std::abort();  // Every error names the source and line.
  }
  return 0;
}
