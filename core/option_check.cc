#include <facetrack/core/option_check.h>

#include <cstdio>

namespace facetrack {

std::string OptionValue(double value) {
  char text[32];
  std::snprintf(text, sizeof(text), "%g", value);
  return text;
}

OptionCheck& OptionCheck::Fail(const char* name, const std::string& rule, double value) {
  return That(false, std::string(name) + " must be " + rule + ", got " + OptionValue(value));
}

OptionCheck& OptionCheck::That(bool holds, const std::string& message) {
  if (ok_ && !holds) {
    *error_ = scope_.empty() ? message : scope_ + " " + message;
    ok_ = false;
  }
  return *this;
}

OptionCheck& OptionCheck::InRange(const char* name, double value, double lo, double hi) {
  if (ok_ && !(value >= lo && value <= hi)) return Fail(name, "in " + OptionValue(lo) + ".." + OptionValue(hi), value);
  return *this;
}

OptionCheck& OptionCheck::AtLeast(const char* name, double value, double lo) {
  if (ok_ && !(value >= lo)) return Fail(name, ">= " + OptionValue(lo), value);
  return *this;
}

OptionCheck& OptionCheck::Above(const char* name, double value, double lo) {
  if (ok_ && !(value > lo)) return Fail(name, "> " + OptionValue(lo), value);
  return *this;
}

OptionCheck& OptionCheck::Below(const char* name, double value, double hi) {
  if (ok_ && !(value < hi)) return Fail(name, "< " + OptionValue(hi), value);
  return *this;
}

}  // namespace facetrack
