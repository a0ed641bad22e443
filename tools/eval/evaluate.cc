#include <facetrack/tools/eval/evaluate.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <limits>
#include <map>
#include <sstream>

#include <facetrack/core/candide_model.h>

namespace facetrack {
namespace {

constexpr double kLostRotationDeg = 15.0;  // Conventions: a frame with a larger rotation error is lost.

std::string Fixed(double v, int digits = 2) {
  if (!std::isfinite(v)) return "-";
  char buffer[32];
  std::snprintf(buffer, sizeof(buffer), "%.*f", digits, v);
  return buffer;
}

}  // namespace

SequenceErrors Evaluate(const std::string& name, const std::vector<TrackingRow>& tracked,
                        const std::vector<TrackingRow>& truth) {
  SequenceErrors e;
  e.name = name;
  e.frames = static_cast<int>(truth.size());
  std::map<int, const TrackingRow*> by_frame;
  for (const TrackingRow& r : tracked) by_frame[r.frame] = &r;
  const size_t num_aus = truth.empty() ? 0 : truth.front().aus.size();
  double sum_sq[6] = {0, 0, 0, 0, 0, 0}, sum_abs[6] = {0, 0, 0, 0, 0, 0};
  int used = 0;
  bool in_loss = false;
  // Per-AU accumulators over the frames kept.
  std::vector<std::vector<double>> au_v(num_aus), au_g(num_aus);
  std::vector<double> au_min(num_aus, std::numeric_limits<double>::infinity());
  std::vector<double> au_max(num_aus, -std::numeric_limits<double>::infinity());
  for (const TrackingRow& g : truth) {
    for (size_t k = 0; k < num_aus && k < g.aus.size(); ++k) {
      au_min[k] = std::min(au_min[k], g.aus[k]);
      au_max[k] = std::max(au_max[k], g.aus[k]);
    }
    const auto it = by_frame.find(g.frame);
    bool lost = it == by_frame.end() || !it->second->success;
    double d[6] = {0, 0, 0, 0, 0, 0};
    if (!lost) {
      const Pose& v = it->second->pose;
      for (int k = 0; k < 3; ++k) d[k] = (v.params[k] - g.pose.params[k]) * kDegreesPerRadian;
      d[3] = (v.scale() - g.pose.scale()) * kModelHalfWidth;
      d[4] = v.tx() - g.pose.tx();
      d[5] = v.ty() - g.pose.ty();
      const double rotation_error = std::max({std::abs(d[0]), std::abs(d[1]), std::abs(d[2])});
      const double translation_error = std::hypot(d[4], d[5]);
      const double quarter_face = 0.5 * kModelHalfWidth * std::abs(g.pose.scale());  // (2 * 0.61 * s) / 4
      lost = !(rotation_error <= kLostRotationDeg) || !(translation_error <= quarter_face);
    }
    if (lost) {
      ++e.lost_frames;
      if (!in_loss) ++e.head_losses;
      in_loss = true;
      continue;
    }
    in_loss = false;
    ++used;
    for (int k = 0; k < 6; ++k) {
      sum_sq[k] += d[k] * d[k];
      sum_abs[k] += std::abs(d[k]);
    }
    for (size_t k = 0; k < num_aus; ++k) {
      const double v = k < it->second->aus.size() ? it->second->aus[k] : std::nan("");
      if (std::isfinite(v) && k < g.aus.size()) {
        au_v[k].push_back(v);
        au_g[k].push_back(g.aus[k]);
      }
    }
  }
  for (int k = 0; k < 6; ++k) {
    e.rms[k] = used > 0 ? std::sqrt(sum_sq[k] / used) : std::nan("");  // eq. 49
    e.mae[k] = used > 0 ? sum_abs[k] / used : std::nan("");
  }
  for (size_t k = 0; k < num_aus; ++k) {
    const size_t n = au_v[k].size();
    double rms = std::nan(""), corr = std::nan("");
    if (n > 0) {
      double ss = 0, mv = 0, mg = 0;
      for (size_t i = 0; i < n; ++i) {
        ss += (au_v[k][i] - au_g[k][i]) * (au_v[k][i] - au_g[k][i]);
        mv += au_v[k][i];
        mg += au_g[k][i];
      }
      rms = std::sqrt(ss / n);
      mv /= n;
      mg /= n;
      double cvg = 0, cvv = 0, cgg = 0;
      for (size_t i = 0; i < n; ++i) {
        cvg += (au_v[k][i] - mv) * (au_g[k][i] - mg);
        cvv += (au_v[k][i] - mv) * (au_v[k][i] - mv);
        cgg += (au_g[k][i] - mg) * (au_g[k][i] - mg);
      }
      if (cvv > 1e-18 && cgg > 1e-18) corr = cvg / std::sqrt(cvv * cgg);
    }
    e.au_rms.push_back(rms);
    e.au_correlation.push_back(corr);
    e.au_truth_range.push_back(au_max[k] - au_min[k]);
  }
  return e;
}

SequenceErrors MeanOver(const std::vector<SequenceErrors>& sequences) {
  SequenceErrors m;
  m.name = "mean";
  if (sequences.empty()) return m;
  const size_t num_aus = sequences.front().au_rms.size();
  m.au_rms.assign(num_aus, 0.0);
  m.au_correlation.assign(num_aus, 0.0);
  m.au_truth_range.assign(num_aus, 0.0);
  std::vector<int> n_rms(num_aus, 0), n_corr(num_aus, 0);
  int n_pose[6] = {0, 0, 0, 0, 0, 0};
  for (const SequenceErrors& s : sequences) {
    m.frames += s.frames;
    m.lost_frames += s.lost_frames;
    m.head_losses += s.head_losses;
    for (int k = 0; k < 6; ++k) {
      if (!std::isfinite(s.rms[k])) continue;
      m.rms[k] += s.rms[k];  // eq. 50
      m.mae[k] += s.mae[k];
      ++n_pose[k];
    }
    for (size_t k = 0; k < num_aus && k < s.au_rms.size(); ++k) {
      if (std::isfinite(s.au_rms[k])) {
        m.au_rms[k] += s.au_rms[k];
        ++n_rms[k];
      }
      if (std::isfinite(s.au_correlation[k])) {
        m.au_correlation[k] += s.au_correlation[k];
        ++n_corr[k];
      }
      m.au_truth_range[k] = std::max(m.au_truth_range[k], s.au_truth_range[k]);
    }
  }
  for (int k = 0; k < 6; ++k) {
    m.rms[k] = n_pose[k] ? m.rms[k] / n_pose[k] : std::nan("");
    m.mae[k] = n_pose[k] ? m.mae[k] / n_pose[k] : std::nan("");
  }
  for (size_t k = 0; k < num_aus; ++k) {
    m.au_rms[k] = n_rms[k] ? m.au_rms[k] / n_rms[k] : std::nan("");
    m.au_correlation[k] = n_corr[k] ? m.au_correlation[k] / n_corr[k] : std::nan("");
  }
  return m;
}

bool ReadBostonGroundTruth(const std::string& path, const double signs[3], std::vector<TrackingRow>* rows,
                           std::string* error) {
  std::ifstream in(path);
  if (!in) {
    *error = path + ": cannot open the Boston ground-truth file";
    return false;
  }
  rows->clear();
  std::string line;
  int line_number = 0;
  while (std::getline(in, line)) {
    ++line_number;
    if (line_number == 1) continue;  // The first row is skipped.
    std::istringstream fields(line);
    std::vector<double> v;
    double x;
    while (fields >> x) v.push_back(x);
    if (v.empty()) continue;
    if (v.size() < 7 || !fields.eof()) {
      *error = path + ":" + std::to_string(line_number) + ": expected at least 7 numbers (roll, pitch, yaw in 5 to 7)";
      return false;
    }
    TrackingRow r;
    r.frame = static_cast<int>(rows->size()) + 1;
    r.success = true;
    r.confidence = 1.0;
    const double roll = v[4], pitch = v[5], yaw = v[6];
    r.pose = Pose(signs[0] * pitch / kDegreesPerRadian, signs[1] * yaw / kDegreesPerRadian, signs[2] * roll / kDegreesPerRadian, 0, 0, 0);
    rows->push_back(r);
  }
  if (rows->empty()) {
    *error = path + ": no ground-truth rows";
    return false;
  }
  return true;
}

void ReferenceToFirstFrame(std::vector<TrackingRow>* rows) {
  const TrackingRow* first = nullptr;
  for (const TrackingRow& r : *rows) {
    if (r.success) {
      first = &r;
      break;
    }
  }
  if (first == nullptr) return;
  const Pose ref = first->pose;
  for (TrackingRow& r : *rows) {
    for (int k = 0; k < 3; ++k) r.pose.params[k] -= ref.params[k];
    for (int k = 3; k < 6; ++k) r.pose.params[k] = 0.0;
  }
}

void AlignToTruthAtFirstFrame(const std::vector<TrackingRow>& truth, std::vector<TrackingRow>* tracked) {
  std::map<int, const TrackingRow*> truth_by_frame;
  for (const TrackingRow& g : truth) truth_by_frame[g.frame] = &g;
  Pose offset;
  bool found = false;
  for (const TrackingRow& r : *tracked) {
    const auto it = truth_by_frame.find(r.frame);
    if (!r.success || it == truth_by_frame.end()) continue;
    for (int k = 0; k < Pose::kSize; ++k) offset.params[k] = r.pose.params[k] - it->second->pose.params[k];
    found = true;
    break;
  }
  if (!found) return;
  for (TrackingRow& r : *tracked) {
    for (int k = 0; k < Pose::kSize; ++k) r.pose.params[k] -= offset.params[k];
  }
}

std::string PoseTableMarkdown(const std::vector<SequenceErrors>& sequences, bool mae) {
  std::ostringstream out;
  const char* m = mae ? "MAE" : "RMS";
  out << "| sequence | " << m
      << " e_xrot (deg) | e_yrot (deg) | e_zrot (deg) | e_rot (deg) | e_scale (px) | e_xtrans (px) "
      << "| e_ytrans (px) | e_trans (px) | lost frames | head losses |\n";
  out << "|---|---|---|---|---|---|---|---|---|---|---|\n";
  std::vector<SequenceErrors> all = sequences;
  if (sequences.size() > 1) all.push_back(MeanOver(sequences));
  for (const SequenceErrors& s : all) {
    const double* e = mae ? s.mae : s.rms;
    out << "| " << s.name << " | " << Fixed(e[0]) << " | " << Fixed(e[1]) << " | " << Fixed(e[2]) << " | "
        << Fixed(e[0] + e[1] + e[2]) << " | " << Fixed(e[3]) << " | " << Fixed(e[4]) << " | " << Fixed(e[5]) << " | "
        << Fixed(e[3] + e[4] + e[5]) << " | " << s.lost_frames << "/" << s.frames << " | " << s.head_losses << " |\n";
  }
  return out.str();
}

std::string AnimationTableMarkdown(const std::vector<SequenceErrors>& sequences) {
  std::ostringstream out;
  const std::vector<std::string>& names = TrackedAnimationUnits();
  out << "| sequence | unit | truth range | RMS error | correlation |\n|---|---|---|---|---|\n";
  for (const SequenceErrors& s : sequences) {
    for (size_t k = 0; k < s.au_rms.size() && k < names.size(); ++k) {
      if (!(s.au_truth_range[k] > 1e-9)) continue;  // Only the units the sequence moves.
      out << "| " << s.name << " | " << names[k] << " | " << Fixed(s.au_truth_range[k], 3) << " | "
          << Fixed(s.au_rms[k], 3) << " | " << Fixed(s.au_correlation[k], 3) << " |\n";
    }
  }
  return out.str();
}

std::string ErrorsCsv(const std::vector<SequenceErrors>& sequences) {
  std::ostringstream out;
  const char* params[6] = {"rx_deg", "ry_deg", "rz_deg", "scale_px", "tx_px", "ty_px"};
  out << "sequence,frames,lost_frames,head_losses";
  for (const char* p : params) out << ",rms_" << p;
  for (const char* p : params) out << ",mae_" << p;
  out << ",e_rot_deg,e_trans_px";
  for (const std::string& au : TrackedAnimationUnits()) out << ",rms_au_" << au << ",corr_au_" << au;
  out << "\n";
  std::vector<SequenceErrors> all = sequences;
  if (sequences.size() > 1) all.push_back(MeanOver(sequences));
  for (const SequenceErrors& s : all) {
    out << s.name << "," << s.frames << "," << s.lost_frames << "," << s.head_losses;
    for (double v : s.rms) out << "," << Fixed(v, 4);
    for (double v : s.mae) out << "," << Fixed(v, 4);
    out << "," << Fixed(s.e_rot(), 4) << "," << Fixed(s.e_trans(), 4);
    for (size_t k = 0; k < TrackedAnimationUnits().size(); ++k) {
      out << "," << (k < s.au_rms.size() ? Fixed(s.au_rms[k], 4) : "-") << ","
          << (k < s.au_correlation.size() ? Fixed(s.au_correlation[k], 4) : "-");
    }
    out << "\n";
  }
  return out.str();
}

std::string CompareTableMarkdown(const std::vector<SequenceErrors>& base, const std::vector<SequenceErrors>& other,
                                 const std::string& base_label, const std::string& other_label) {
  std::ostringstream out;
  out << "de = e(" << other_label << ") - e(" << base_label << "); positive: " << base_label << " is better.\n\n";
  out << "| sequence | de_rot (deg) | de_trans (px) | head losses " << base_label << " | head losses " << other_label
      << " |\n|---|---|---|---|---|\n";
  for (const SequenceErrors& b : base) {
    for (const SequenceErrors& o : other) {
      if (o.name != b.name) continue;
      out << "| " << b.name << " | " << Fixed(o.e_rot() - b.e_rot()) << " | " << Fixed(o.e_trans() - b.e_trans())
          << " | " << b.head_losses << " | " << o.head_losses << " |\n";
    }
  }
  return out.str();
}

}  // namespace facetrack
