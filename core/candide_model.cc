#include <facetrack/core/candide_model.h>

#include <glog/logging.h>

#include <cctype>

namespace facetrack {
namespace {

int FindUnit(const std::vector<DeformationUnit>& units, const std::string& name) {
  const std::string wanted = NormalizeUnitName(name);
  for (size_t i = 0; i < units.size(); ++i) {
    if (units[i].column_name == wanted) return static_cast<int>(i);
  }
  return -1;
}

bool StartsWithPrefix(const std::string& s, const std::string& prefix) {
  return s.size() >= prefix.size() && s.compare(0, prefix.size(), prefix) == 0;
}

}  // namespace

std::string NormalizeUnitName(const std::string& name) {
  // Drop parenthesised parts: "(AU26/27)".
  std::string text;
  int depth = 0;
  for (char c : name) {
    if (c == '(') {
      ++depth;
    } else if (c == ')') {
      if (depth > 0) --depth;
    } else if (depth == 0) {
      text += static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    }
  }
  // Split into words.
  std::vector<std::string> words;
  std::string word;
  for (char c : text) {
    if (std::isspace(static_cast<unsigned char>(c)) || c == '_') {
      if (!word.empty()) words.push_back(word);
      word.clear();
    } else {
      word += c;
    }
  }
  if (!word.empty()) words.push_back(word);
  // Drop the unit prefix: "auv11", "fap31", or "fap" followed by a number word.
  auto is_digits = [](const std::string& s, size_t from) {
    if (from >= s.size()) return false;
    for (size_t i = from; i < s.size(); ++i) {
      if (!std::isdigit(static_cast<unsigned char>(s[i]))) return false;
    }
    return true;
  };
  if (!words.empty()) {
    const std::string& w = words.front();
    if ((StartsWithPrefix(w, "auv") && is_digits(w, 3)) || (StartsWithPrefix(w, "fap") && is_digits(w, 3))) {
      words.erase(words.begin());
    } else if ((w == "auv" || w == "fap") && words.size() > 1 && is_digits(words[1], 0)) {
      words.erase(words.begin(), words.begin() + 2);
    }
  }
  std::string out;
  for (const std::string& w : words) {
    if (!out.empty()) out += '_';
    // "Eyes, width" -> "eyes_width": punctuation other than '_' is dropped.
    for (char c : w) {
      if (std::isalnum(static_cast<unsigned char>(c))) out += c;
    }
  }
  return out;
}

int CandideModel::FindAnimationUnit(const std::string& name) const { return FindUnit(animation_units, name); }

int CandideModel::FindShapeUnit(const std::string& name) const { return FindUnit(shape_units, name); }

void CandideModel::AddUnit(const DeformationUnit& unit, double weight, Eigen::Matrix3Xd* shape) {
  for (const auto& [vertex, delta] : unit.displacements) {
    shape->col(vertex) += weight * delta;
  }
}

Eigen::Matrix3Xd CandideModel::Deform(const Eigen::VectorXd& sigma, const Eigen::VectorXd& alpha) const {
  CHECK_EQ(sigma.size(), static_cast<Eigen::Index>(shape_units.size()));
  CHECK_EQ(alpha.size(), static_cast<Eigen::Index>(animation_units.size()));
  Eigen::Matrix3Xd g = vertices;  // eq. 5: g = g0 + S*sigma + A*alpha
  for (size_t i = 0; i < shape_units.size(); ++i) {
    if (sigma[i] != 0.0) AddUnit(shape_units[i], sigma[i], &g);
  }
  for (size_t i = 0; i < animation_units.size(); ++i) {
    if (alpha[i] != 0.0) AddUnit(animation_units[i], alpha[i], &g);
  }
  return g;
}

}  // namespace facetrack
