#pragma once

#include <string>
#include <vector>

#include <facetrack/trackers/pipeline.h>

namespace facetrack {

// Median, 90th percentile and maximum of a series of milliseconds.
struct TimingStats {
  size_t count = 0;
  double median = 0.0, p90 = 0.0, max = 0.0, mean = 0.0;
};
TimingStats ComputeStats(std::vector<double> ms);

// Milliseconds per frame of each pipeline stage, as the rows of the thesis's
// table 10: the tracking frames apart from the frames that ran the detector,
// and of those the first detection (every size, once per input) apart from
// the re-detections after a loss. A tracking frame with a drift check stays a
// tracking frame; the check's own time has a row. One input's frames, in order.
class StageTimings {
 public:
  // The rows in print order, as (label, CSV key).
  static const std::vector<std::pair<std::string, std::string>>& Rows();

  void Add(const FrameResult& r);
  void AddDecode(double ms) { decode_.push_back(ms); }
  // The frames added next are another pass over an input, with a fresh
  // pipeline: its first placement counts as a first detection again.
  void StartPass() { placed_ = false; }
  TimingStats Stats(const std::string& key) const;

  // The table in Markdown (with the decoding row when frames were timed).
  std::string Markdown() const;
  // One CSV line per row: "<prefix>key,count,median_ms,p90_ms,max_ms,mean_ms".
  std::string Csv(const std::string& prefix) const;
  static std::string CsvHeader(const std::string& prefix_columns);

 private:
  const std::vector<double>& Series(const std::string& key) const;
  std::vector<double> convert_, flow_lk_, flow_fit_, templ_, mouth_, eyebrows_, drift_, views_, total_, detect_,
      detector_, decode_, first_detect_;
  bool placed_ = false;  // The face was placed once: later detector frames are re-detections.
};

}  // namespace facetrack
