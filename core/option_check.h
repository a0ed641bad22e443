#pragma once

#include <string>
#include <utility>

namespace facetrack {

// The rules of an options struct's Check(std::string* error), as a chain:
//
//   return OptionCheck("template", error)
//       .InRange("grid_step_px", grid_step_px, 1, 200)
//       .Above("loss_contrast", loss_contrast, 0.0)
//       .ok() && solve.Check(error);
//
// The first rule broken writes "<scope> <name> must be <rule>, got <value>"
// to *error (NaN breaks every rule); the later ones are not checked.
class OptionCheck {
 public:
  // scope: what the options are for ("template", "optical flow"; "" for none).
  OptionCheck(std::string scope, std::string* error) : scope_(std::move(scope)), error_(error) {}

  OptionCheck& InRange(const char* name, double value, double lo, double hi);  // lo <= value <= hi
  OptionCheck& AtLeast(const char* name, double value, double lo);             // value >= lo
  OptionCheck& Above(const char* name, double value, double lo);               // value > lo
  OptionCheck& Below(const char* name, double value, double hi);               // value < hi
  // A rule of its own: where it does not hold, "<scope> <message>".
  OptionCheck& That(bool holds, const std::string& message);

  bool ok() const { return ok_; }

 private:
  OptionCheck& Fail(const char* name, const std::string& rule, double value);

  const std::string scope_;
  std::string* const error_;
  bool ok_ = true;
};

// A number as a message shows it: 0, -1, 0.25, 1e-06.
std::string OptionValue(double value);

}  // namespace facetrack
