#pragma once

#include <Eigen/Core>
#include <fstream>
#include <istream>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include <facetrack/core/camera.h>
#include <facetrack/core/pose.h>

namespace facetrack {

// The ten animation units of the thesis's trackers, in the conventions' column order.
const std::vector<std::string>& TrackedAnimationUnits();

// One row of the tracking CSV (docs/conventions.md).
struct TrackingRow {
  int frame = 0;  // 1-based.
  double timestamp_s = 0.0;
  double confidence = 0.0;  // 0..1
  bool success = false;
  Pose pose;                                 // Written only when success.
  std::vector<double> aus;                   // One per AU column, written only when success.
  // OpenFace's pose_Tx..pose_Rz (SetCameraPose), written only when success
  // and the writer has the columns.
  Eigen::Vector3d pose_t_mm = Eigen::Vector3d::Zero();
  Eigen::Vector3d pose_r_rad = Eigen::Vector3d::Zero();
  std::optional<double> occluded;            // Ground truth only.
  std::vector<Eigen::Vector2d> points_px;  // Optional x_i, y_i columns.
};

// Fills the row's pose_T* and pose_R* from its pose through a pinhole
// camera (core/camera.h, ToCameraFrame; docs/camera.md): the model origin in
// millimetres and the head's rotation as OpenFace's Euler angles, both in
// OpenCV's camera frame (x right, y down, z forward).
void SetCameraPose(const Camera& pinhole, TrackingRow* row);

// Writes a tracking or ground-truth CSV to a temporary file beside `path`
// and renames it over `path` in Close(), so a reader never sees half a file:
// an interrupted run leaves the old file or none. Rows are flushed as they are
// written (to the temporary file) so a long run can be watched.
class TrackingCsvWriter {
 public:
  // au_names: column names without the au_ prefix. with_occluded: the ground
  // truth's extra column. with_camera_pose: OpenFace's pose_Tx, pose_Ty,
  // pose_Tz, pose_Rx, pose_Ry, pose_Rz after the AUs. num_points > 0 adds
  // x_0.., y_0.. columns (the vertices or the 68 landmarks).
  TrackingCsvWriter(std::string path, std::vector<std::string> au_names, bool with_occluded, bool with_camera_pose,
                    int num_points = 0);
  ~TrackingCsvWriter();  // Without Close(), the temporary file is removed.

  bool Open(std::string* error);
  void Write(const TrackingRow& row);
  bool Close(std::string* error);  // Flush, check, rename.

 private:
  std::string path_;
  std::string temp_path_;
  std::vector<std::string> au_names_;
  bool with_occluded_;
  bool with_camera_pose_;
  int num_points_;
  std::ofstream out_;
  bool open_ = false;
};

// A CSV file as columns of text, for the evaluator. Quoting is not supported
// (the conventions forbid it).
struct CsvTable {
  std::vector<std::string> header;
  std::vector<std::vector<std::string>> rows;
  std::vector<int> line_numbers;  // Of each row in the file, 1-based.
  int Column(const std::string& name) const;  // -1 when absent.
};
bool ReadCsv(const std::string& path, CsvTable* table, std::string* error);
// The same from a stream; errors name `path` and the line.
bool ParseCsv(std::istream& in, const std::string& path, CsvTable* table, std::string* error);

// Tracking rows from a CSV of the conventions; AUs in `au_names` order (NaN
// where a column is absent). Errors name the file, line and column.
bool ReadTrackingCsv(const std::string& path, const std::vector<std::string>& au_names, std::vector<TrackingRow>* rows,
                     std::string* error);
// The same from a table read already (`path` for the messages).
bool TrackingRowsFromTable(const CsvTable& table, const std::string& path, const std::vector<std::string>& au_names,
                           std::vector<TrackingRow>* rows, std::string* error);

}  // namespace facetrack
