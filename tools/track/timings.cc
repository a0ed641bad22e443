#include <facetrack/tools/track/timings.h>

#include <algorithm>
#include <cstdio>
#include <numeric>

namespace facetrack {

TimingStats ComputeStats(std::vector<double> ms) {
  TimingStats s;
  s.count = ms.size();
  if (ms.empty()) return s;
  std::sort(ms.begin(), ms.end());
  s.median = ms[ms.size() / 2];
  s.p90 = ms[std::min(ms.size() - 1, ms.size() * 9 / 10)];
  s.max = ms.back();
  s.mean = std::accumulate(ms.begin(), ms.end(), 0.0) / static_cast<double>(ms.size());
  return s;
}

const std::vector<std::pair<std::string, std::string>>& StageTimings::Rows() {
  static const std::vector<std::pair<std::string, std::string>> kRows = {
      {"decoding", "decode"},
      {"grey, smoothing, pyramid", "convert"},
      {"optical flow: Lucas-Kanade", "flow_lk"},
      {"optical flow: pose fit", "flow_fit"},
      {"template refinement", "template"},
      {"mouth", "mouth"},
      {"eyebrows (both)", "eyebrows"},
      {"drift checks (the frames with one)", "drift"},
      {"placement views and their fit (the tracked frames with one)", "views"},
      {"total tracking, without decoding", "total"},
      {"first detection: frames until the face is first placed", "first_detect"},
      {"re-detection frames: the detector after a loss", "detect_frames"},
      {"... of which the detector (face, eyes, lip line)", "detector"}};
  return kRows;
}

void StageTimings::Add(const FrameResult& r) {
  if (r.timings.detect_ms > 0.0) {
    if (placed_) {
      detect_.push_back(r.timings.total_ms);
      detector_.push_back(r.timings.detect_ms);
    } else {
      first_detect_.push_back(r.timings.total_ms);
    }
    placed_ = placed_ || r.status == FrameStatus::kPlaced;
    return;
  }
  convert_.push_back(r.timings.convert_ms);
  flow_lk_.push_back(r.timings.flow_lk_ms);
  flow_fit_.push_back(r.timings.flow_fit_ms);
  templ_.push_back(r.timings.template_ms);
  mouth_.push_back(r.timings.mouth_ms);
  eyebrows_.push_back(r.timings.eyebrows_ms);
  if (r.drift_checked) drift_.push_back(r.timings.drift_ms);
  if (r.timings.views_ms > 0.0) views_.push_back(r.timings.views_ms);
  total_.push_back(r.timings.total_ms);
}

const std::vector<double>& StageTimings::Series(const std::string& key) const {
  if (key == "decode") return decode_;
  if (key == "convert") return convert_;
  if (key == "flow_lk") return flow_lk_;
  if (key == "flow_fit") return flow_fit_;
  if (key == "template") return templ_;
  if (key == "mouth") return mouth_;
  if (key == "eyebrows") return eyebrows_;
  if (key == "drift") return drift_;
  if (key == "views") return views_;
  if (key == "total") return total_;
  if (key == "detector") return detector_;
  if (key == "first_detect") return first_detect_;
  return detect_;
}

TimingStats StageTimings::Stats(const std::string& key) const { return ComputeStats(Series(key)); }

std::string StageTimings::Markdown() const {
  std::string out = "| stage (ms per frame) | frames | median | p90 | max |\n|---|---|---|---|---|\n";
  char line[160];
  for (const auto& [label, key] : Rows()) {
    if (key == "decode" && decode_.empty()) continue;
    const TimingStats s = Stats(key);
    if (s.count == 0) {
      std::snprintf(line, sizeof(line), "| %s | 0 | - | - | - |\n", label.c_str());
    } else {
      std::snprintf(line, sizeof(line), "| %s | %zu | %.3f | %.3f | %.3f |\n", label.c_str(), s.count, s.median, s.p90,
                    s.max);
    }
    out += line;
  }
  return out;
}

std::string StageTimings::CsvHeader(const std::string& prefix_columns) {
  return prefix_columns + "stage,frames,median_ms,p90_ms,max_ms,mean_ms\n";
}

std::string StageTimings::Csv(const std::string& prefix) const {
  std::string out;
  char line[200];
  for (const auto& [label, key] : Rows()) {
    const TimingStats s = Stats(key);
    std::snprintf(line, sizeof(line), "%s%s,%zu,%.4f,%.4f,%.4f,%.4f\n", prefix.c_str(), key.c_str(), s.count, s.median,
                  s.p90, s.max, s.mean);
    out += line;
  }
  return out;
}

}  // namespace facetrack
