#include <facetrack/test/catch.h>  // First: see the header.

#include <facetrack/core/option_check.h>

#include <cmath>
#include <limits>

TEST_CASE("OptionCheck names the option, its rule and the value refused; the first rule broken wins",
          "[core][options]") {
  std::string error;
  CHECK(facetrack::OptionCheck("flow", &error).InRange("levels", 3, 0, 6).Above("c", 2.0, 0.0).ok());
  CHECK(error.empty());
  CHECK_FALSE(facetrack::OptionCheck("flow", &error).InRange("levels", 7, 0, 6).Above("c", -1.0, 0.0).ok());
  CHECK(error == "flow levels must be in 0..6, got 7");
  CHECK_FALSE(facetrack::OptionCheck("", &error).AtLeast("jobs", -1, 0).ok());
  CHECK(error == "jobs must be >= 0, got -1");
  CHECK_FALSE(facetrack::OptionCheck("template", &error).Above("share", 0.0, 0.0).ok());
  CHECK(error == "template share must be > 0, got 0");
  CHECK_FALSE(facetrack::OptionCheck("template", &error).Below("inset", 0.5, 0.5).ok());
  CHECK(error == "template inset must be < 0.5, got 0.5");
  CHECK_FALSE(facetrack::OptionCheck("mouth", &error).That(false, "corners do not fit").ok());
  CHECK(error == "mouth corners do not fit");
  // NaN breaks every rule (a flag of "nan" must not pass as in range).
  const double nan = std::numeric_limits<double>::quiet_NaN();
  CHECK_FALSE(facetrack::OptionCheck("", &error).InRange("w", nan, 0.0, 1.0).ok());
  CHECK(error == "w must be in 0..1, got nan");
  CHECK_FALSE(facetrack::OptionCheck("", &error).AtLeast("w", nan, 0.0).ok());
  CHECK_FALSE(facetrack::OptionCheck("", &error).Above("w", nan, 0.0).ok());
  CHECK_FALSE(facetrack::OptionCheck("", &error).Below("w", nan, 0.0).ok());
}
