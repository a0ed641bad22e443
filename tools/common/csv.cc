#include <facetrack/tools/common/csv.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <sstream>

#include <facetrack/tools/common/cli.h>

namespace facetrack {

const std::vector<std::string>& TrackedAnimationUnits() {
  static const std::vector<std::string> kUnits = {
      "upper_lip_raiser",  "jaw_drop",          "lip_stretcher",     "lip_corner_depressor", "raise_l_i_eyebrow",
      "raise_l_m_eyebrow", "raise_l_o_eyebrow", "raise_r_i_eyebrow", "raise_r_m_eyebrow",    "raise_r_o_eyebrow"};
  return kUnits;
}

void SetCameraPose(const Camera& pinhole, TrackingRow* row) {
  const CameraFramePose in_camera = ToCameraFrame(row->pose, pinhole);
  row->pose_t_mm = kMillimetresPerModelUnit * in_camera.translation;
  row->pose_r_rad = EulerAnglesFromRotation(in_camera.rotation);
}

TrackingCsvWriter::TrackingCsvWriter(std::string path, std::vector<std::string> au_names, bool with_occluded,
                                     bool with_camera_pose, int num_points)
    : path_(std::move(path)),
      au_names_(std::move(au_names)),
      with_occluded_(with_occluded),
      with_camera_pose_(with_camera_pose),
      num_points_(num_points) {
  temp_path_ = TempPathFor(path_);
}

TrackingCsvWriter::~TrackingCsvWriter() {
  if (open_) {
    out_.close();
    std::remove(temp_path_.c_str());
  }
}

bool TrackingCsvWriter::Open(std::string* error) {
  out_.open(temp_path_, std::ios::out | std::ios::trunc);
  if (!out_) {
    *error = path_ + ": cannot write (is the folder there and writable?)";
    return false;
  }
  open_ = true;
  out_ << "frame,face_id,timestamp,confidence,success,p_scale,p_rx,p_ry,p_rz,p_tx,p_ty";
  for (const std::string& au : au_names_) out_ << ",au_" << au;
  if (with_camera_pose_) out_ << ",pose_Tx,pose_Ty,pose_Tz,pose_Rx,pose_Ry,pose_Rz";
  if (with_occluded_) out_ << ",occluded";
  for (int i = 0; i < num_points_; ++i) out_ << ",x_" << i;
  for (int i = 0; i < num_points_; ++i) out_ << ",y_" << i;
  out_ << "\n";
  return true;
}

void TrackingCsvWriter::Write(const TrackingRow& row) {
  char buffer[64];
  auto number = [&](double v, const char* format) {
    std::snprintf(buffer, sizeof(buffer), format, v);
    out_ << ',' << buffer;
  };
  out_ << row.frame << ",0";
  number(row.timestamp_s, "%.6f");
  number(row.confidence, "%.4f");
  out_ << ',' << (row.success ? 1 : 0);
  const Pose& p = row.pose;
  if (row.success) {
    number(p.scale(), "%.6f");
    number(p.rx(), "%.8f");
    number(p.ry(), "%.8f");
    number(p.rz(), "%.8f");
    number(p.tx(), "%.6f");
    number(p.ty(), "%.6f");
    for (size_t i = 0; i < au_names_.size(); ++i) number(i < row.aus.size() ? row.aus[i] : 0.0, "%.6f");
    if (with_camera_pose_) {
      for (int k = 0; k < 3; ++k) number(row.pose_t_mm[k], "%.3f");
      for (int k = 0; k < 3; ++k) number(row.pose_r_rad[k], "%.6f");
    }
  } else {
    for (size_t i = 0; i < 6 + au_names_.size() + (with_camera_pose_ ? 6 : 0); ++i) out_ << ',';
  }
  if (with_occluded_) number(row.occluded.value_or(0.0), "%.5f");
  if (num_points_ > 0) {
    for (int axis = 0; axis < 2; ++axis) {
      for (int i = 0; i < num_points_; ++i) {
        if (row.success && i < static_cast<int>(row.points_px.size())) {
          number(row.points_px[i][axis], "%.3f");
        } else {
          out_ << ',';
        }
      }
    }
  }
  out_ << '\n';
  out_.flush();
}

bool TrackingCsvWriter::Close(std::string* error) {
  if (!open_) {
    *error = path_ + ": not open";
    return false;
  }
  out_.flush();
  const bool good = static_cast<bool>(out_);
  out_.close();
  open_ = false;
  if (!good) {
    std::remove(temp_path_.c_str());
    *error = path_ + ": write failed (disk full?)";
    return false;
  }
  return RenameIntoPlace(temp_path_, path_, error);
}

int CsvTable::Column(const std::string& name) const {
  for (size_t i = 0; i < header.size(); ++i) {
    if (header[i] == name) return static_cast<int>(i);
  }
  return -1;
}

namespace {

std::vector<std::string> SplitComma(const std::string& line) {
  std::vector<std::string> fields;
  std::string field;
  for (char c : line) {
    if (c == ',') {
      fields.push_back(field);
      field.clear();
    } else if (c != '\r') {
      field += c;
    }
  }
  fields.push_back(field);
  return fields;
}

}  // namespace

bool ReadCsv(const std::string& path, CsvTable* table, std::string* error) {
  std::ifstream in(path);
  if (!in || std::filesystem::is_directory(path)) {
    *error = path + ": cannot open the CSV file";
    return false;
  }
  return ParseCsv(in, path, table, error);
}

bool ParseCsv(std::istream& in, const std::string& path, CsvTable* table, std::string* error) {
  table->header.clear();
  table->rows.clear();
  std::string line;
  int line_number = 0;
  while (std::getline(in, line)) {
    ++line_number;
    if (line.empty() || line == "\r") continue;
    std::vector<std::string> fields = SplitComma(line);
    for (std::string& f : fields) {
      const size_t b = f.find_first_not_of(' ');
      f = b == std::string::npos ? "" : f.substr(b, f.find_last_not_of(' ') - b + 1);
    }
    if (table->header.empty()) {
      table->header = fields;
      continue;
    }
    if (fields.size() != table->header.size()) {
      *error = path + ":" + std::to_string(line_number) + ": " + std::to_string(fields.size()) +
               " fields, the header has " + std::to_string(table->header.size()) + " (truncated or malformed row)";
      return false;
    }
    table->rows.push_back(std::move(fields));
    table->line_numbers.push_back(line_number);
  }
  if (table->header.empty()) {
    *error = path + ": the CSV file is empty";
    return false;
  }
  return true;
}

bool ReadTrackingCsv(const std::string& path, const std::vector<std::string>& au_names, std::vector<TrackingRow>* rows,
                     std::string* error) {
  CsvTable table;
  return ReadCsv(path, &table, error) && TrackingRowsFromTable(table, path, au_names, rows, error);
}

bool TrackingRowsFromTable(const CsvTable& table, const std::string& path, const std::vector<std::string>& au_names,
                           std::vector<TrackingRow>* rows, std::string* error) {
  const char* required[] = {"frame", "success", "p_scale", "p_rx", "p_ry", "p_rz", "p_tx", "p_ty"};
  for (const char* name : required) {
    if (table.Column(name) < 0) {
      *error = path + ": no column '" + name + "' (not a tracking CSV of the conventions)";
      return false;
    }
  }
  const int c_frame = table.Column("frame"), c_success = table.Column("success");
  const int c_time = table.Column("timestamp"), c_conf = table.Column("confidence"), c_occ = table.Column("occluded");
  const int c_pose[6] = {table.Column("p_rx"),    table.Column("p_ry"), table.Column("p_rz"),
                         table.Column("p_scale"), table.Column("p_tx"), table.Column("p_ty")};
  std::vector<int> c_au;
  for (const std::string& au : au_names) c_au.push_back(table.Column("au_" + au));
  rows->clear();
  for (size_t r = 0; r < table.rows.size(); ++r) {
    const std::vector<std::string>& f = table.rows[r];
    const int line = table.line_numbers[r];
    std::string bad_column;
    auto parse = [&](int column, double fallback) {
      if (column < 0 || f[column].empty()) return fallback;
      char* end = nullptr;
      const double v = std::strtod(f[column].c_str(), &end);
      if (end == f[column].c_str() || *end != '\0' || !std::isfinite(v)) bad_column = table.header[column];
      return v;
    };
    TrackingRow row;
    const double frame = parse(c_frame, 0);
    if (!(frame >= 0.0 && frame <= 1e9 && frame == std::floor(frame))) bad_column = "frame (not a frame number)";
    row.frame = bad_column.empty() ? static_cast<int>(frame) : 0;
    row.success = parse(c_success, 0) != 0.0;
    row.timestamp_s = parse(c_time, 0.0);
    row.confidence = parse(c_conf, row.success ? 1.0 : 0.0);
    if (c_occ >= 0) row.occluded = parse(c_occ, 0.0);
    const double nan = std::nan("");
    if (row.success) {
      for (int k = 0; k < 6; ++k) {
        row.pose.params[k] = parse(c_pose[k], nan);
        if (f[c_pose[k]].empty()) bad_column = table.header[c_pose[k]] + " (empty in a success row)";
      }
    }
    for (int c : c_au) row.aus.push_back(row.success ? parse(c, nan) : nan);
    if (!bad_column.empty()) {
      *error = path + ":" + std::to_string(line) + ": bad value in column " + bad_column;
      return false;
    }
    rows->push_back(std::move(row));
  }
  return true;
}

}  // namespace facetrack
