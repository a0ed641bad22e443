#pragma once

#include <facetrack/test/catch.h>  // First: see the header.

#include <string>

#include <facetrack/core/candide_model.h>
#include <facetrack/core/wfm_parser.h>

namespace facetrack::test {

inline std::string ModelPath() { return std::string(FACETRACK_TEST_DATA_DIR) + "/models/candide3.wfm"; }

// The CANDIDE-3 model of ../shared/data, loaded once; the test fails when it
// cannot be read.
inline const CandideModel& Candide() {
  static const CandideModel model = [] {
    CandideModel m;
    std::string error;
    const bool ok = LoadWfm(ModelPath(), &m, &error);
    INFO(error);
    REQUIRE(ok);
    return m;
  }();
  return model;
}

}  // namespace facetrack::test
