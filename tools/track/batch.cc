#include <facetrack/tools/track/batch.h>

#include <fcntl.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

#include <facetrack/tools/common/cli.h>

namespace facetrack {
namespace fs = std::filesystem;
namespace {

using Clock = std::chrono::steady_clock;

std::string StatusText(int status) {
  switch (status) {
    case kInputOk:
      return "ok";
    case kInputBad:
      return "bad input";
    case kInputNoFace:
      return "no face";
    case kInputCrashed:
      return "crashed";
    default:
      return "failed";
  }
}

std::string Quoted(const std::string& text) {
  std::string out = "\"";
  for (char c : text) {
    if (c == '"') out += '"';
    out += (c == '\n' || c == '\r') ? ' ' : c;
  }
  return out + "\"";
}

constexpr char kSummaryHeader[] =
    "name,status,status_text,frames,tracked_share,head_losses,detections,ms_per_frame,decode_ms_per_frame,seconds,"
    "input,message,drift_checks,replacements,camera,fx,fy,cx,cy,settings";

// The summary row of one finished input.
struct Row {
  int status = kInputOk;
  std::string settings;  // SettingsId() of the run that tracked it.
  std::string text;      // The CSV line, without the newline.
};

// 16 hex digits that change with the settings (FNV-1a, 64 bits): the same on
// every machine and build, so that a later --resume can compare.
std::string SettingsId(const std::string& settings) {
  uint64_t h = 14695981039346656037ull;
  for (unsigned char c : settings) {
    h ^= c;
    h *= 1099511628211ull;
  }
  char text[17];
  std::snprintf(text, sizeof(text), "%016llx", static_cast<unsigned long long>(h));
  return text;
}

Row MakeRow(const BatchInput& in, const TrackReport& r, double seconds, const std::string& settings) {
  char numbers[256];
  std::snprintf(numbers, sizeof(numbers), "%d,%s,%d,%.4f,%d,%d,%.3f,%.3f,%.2f", r.status, StatusText(r.status).c_str(),
                r.frames, r.frames > 0 ? static_cast<double>(r.tracked) / r.frames : 0.0, r.head_losses, r.detections,
                r.frames > 0 ? r.tracking_ms / r.frames : 0.0, r.frames > 0 ? r.decode_ms / r.frames : 0.0, seconds);
  // The camera's intrinsics where it has them (a pinhole), else empty.
  char camera[160] = ",,,";
  if (r.final_camera.pinhole()) {
    std::snprintf(camera, sizeof(camera), "%.1f,%.1f,%.1f,%.1f", r.final_camera.fx, r.final_camera.fy,
                  r.final_camera.cx, r.final_camera.cy);
  }
  const std::string id = SettingsId(settings);
  return {r.status, id,
          in.name + "," + numbers + "," + Quoted(in.input.Name()) + "," + Quoted(r.message) + "," +
              std::to_string(r.drift_checks) + "," + std::to_string(r.replacements) + "," + r.camera_source + "," +
              camera + "," + id};
}

// Writes text to path through a temporary file and a rename.
bool WriteAtomically(const std::string& path, const std::string& text, std::string* error) {
  const std::string temp = TempPathFor(path);
  {
    std::ofstream out(temp, std::ios::trunc);
    out << text;
    out.flush();
    if (!out) {
      out.close();
      std::remove(temp.c_str());
      *error = path + ": cannot write";
      return false;
    }
  }
  return RenameIntoPlace(temp, path, error);
}

// The previous run's row from <name>.result.csv, when there is one.
bool ReadResult(const std::string& path, Row* row) {
  std::ifstream in(path);
  std::string header, line;
  if (!std::getline(in, header) || header != kSummaryHeader || !std::getline(in, line)) return false;
  const size_t comma = line.find(',');
  if (comma == std::string::npos) return false;
  row->status = std::atoi(line.c_str() + comma + 1);
  row->settings = line.substr(line.rfind(',') + 1);
  row->text = line;
  return true;
}

// What a child sends its parent through a pipe: the report's numbers and message.
std::string EncodeReport(const TrackReport& r) {
  std::ostringstream out;
  out.precision(17);
  out << r.status << ' ' << r.frames << ' ' << r.tracked << ' ' << r.head_losses << ' ' << r.detections << ' '
      << r.drift_checks << ' ' << r.replacements << ' ' << r.csv_written << ' ' << r.tracking_ms << ' ' << r.decode_ms
      << ' ' << (r.camera_source.empty() ? "-" : r.camera_source) << ' ' << r.final_camera.pinhole() << ' '
      << r.final_camera.fx << ' ' << r.final_camera.fy << ' ' << r.final_camera.cx << ' ' << r.final_camera.cy << '\n'
      << r.message;
  return out.str();
}

bool DecodeReport(const std::string& text, TrackReport* r) {
  std::istringstream in(text);
  bool pinhole = false;
  double fx = 0.0, fy = 0.0, cx = 0.0, cy = 0.0;
  if (!(in >> r->status >> r->frames >> r->tracked >> r->head_losses >> r->detections >> r->drift_checks >>
        r->replacements >> r->csv_written >> r->tracking_ms >> r->decode_ms >> r->camera_source >> pinhole >> fx >>
        fy >> cx >> cy)) {
    return false;
  }
  if (r->camera_source == "-") r->camera_source.clear();
  r->final_camera = pinhole ? Camera::Pinhole(fx, fy, cx, cy) : Camera::WeakPerspective();
  in.get();
  std::getline(in, r->message, '\0');
  return true;
}

struct Running {
  size_t index = 0;
  int report_fd = -1;
  std::string log_temp;
  Clock::time_point start;
  bool timed_out = false;  // Killed for running over BatchOptions::input_timeout_s.
};

std::string ReadAll(int fd) {
  std::string out;
  char buffer[4096];
  for (;;) {
    const ssize_t n = read(fd, buffer, sizeof(buffer));
    if (n > 0) {
      out.append(buffer, static_cast<size_t>(n));
    } else if (n < 0 && errno == EINTR) {
      continue;
    } else {
      break;
    }
  }
  return out;
}

// The output paths of one input.
struct Outputs {
  std::string csv, log, result, overlay, sheet;
};

Outputs OutputsOf(const BatchOptions& options, const BatchInput& in) {
  const fs::path dir(options.out_dir);
  Outputs o;
  o.csv = (dir / (in.name + ".csv")).string();
  o.log = (dir / (in.name + ".log")).string();
  o.result = (dir / (in.name + ".result.csv")).string();
  if (options.overlays) o.overlay = (dir / (in.name + ".overlay.avi")).string();
  if (options.contact_sheets) o.sheet = (dir / (in.name + ".sheet.jpg")).string();
  return o;
}

// Removes the temporary files an interrupted earlier run left for these
// outputs (TempPathFor's pattern: .<stem>.tmp<pid><ext>), and no other.
void RemoveStaleTemporaries(const std::string& out_dir, const std::set<std::string>& output_names) {
  std::error_code ec;
  for (const auto& entry : fs::directory_iterator(out_dir, ec)) {
    // ".<stem>.tmp<digits><ext>" names the output "<stem><ext>".
    const std::string file = entry.path().filename().string();
    if (file.size() < 2 || file[0] != '.') continue;
    const size_t tmp = file.rfind(".tmp");
    if (tmp == std::string::npos || tmp < 2) continue;
    size_t end = tmp + 4;
    while (end < file.size() && std::isdigit(static_cast<unsigned char>(file[end]))) ++end;
    if (end == tmp + 4 || (end < file.size() && file[end] != '.')) continue;
    const std::string ext = file.substr(end);
    if (ext.find('.', 1) != std::string::npos) continue;
    if (output_names.count(file.substr(1, tmp - 1) + ext)) fs::remove(entry.path(), ec);
  }
}

}  // namespace

bool CollectInputs(const std::vector<std::string>& videos, const std::string& input_dir, const std::string& input_list,
                   std::vector<BatchInput>* inputs, std::string* error) {
  std::vector<std::string> paths = videos;
  std::error_code ec;
  if (!input_dir.empty()) {
    if (!fs::is_directory(input_dir, ec)) {
      *error = input_dir + ": not a folder";
      return false;
    }
    std::vector<std::string> found;
    for (const auto& entry : fs::directory_iterator(input_dir, ec)) {
      if (entry.is_regular_file(ec) && IsVideoFile(entry.path().string())) found.push_back(entry.path().string());
    }
    if (ec) {
      *error = input_dir + ": cannot list the folder: " + ec.message();
      return false;
    }
    if (found.empty()) {
      *error = input_dir + ": no videos in the folder (looked for .avi, .mp4, .mov, .mkv, ...)";
      return false;
    }
    std::sort(found.begin(), found.end());
    paths.insert(paths.end(), found.begin(), found.end());
  }
  if (!input_list.empty()) {
    std::ifstream in(input_list);
    if (!in) {
      *error = input_list + ": cannot read the list of inputs";
      return false;
    }
    const fs::path base = fs::path(input_list).parent_path();
    std::string line;
    int count = 0;
    while (std::getline(in, line)) {
      while (!line.empty() && std::isspace(static_cast<unsigned char>(line.back()))) line.pop_back();
      size_t start = 0;
      while (start < line.size() && std::isspace(static_cast<unsigned char>(line[start]))) ++start;
      line = line.substr(start);
      if (line.empty() || line[0] == '#') continue;
      const fs::path p(line);
      paths.push_back(p.is_absolute() ? line : (base / p).string());
      ++count;
    }
    if (count == 0) {
      *error = input_list + ": the list names no input";
      return false;
    }
  }
  std::set<std::string> seen;
  for (const std::string& path : paths) {
    const std::string key = fs::absolute(path, ec).lexically_normal().string();
    if (!seen.insert(key).second) continue;
    BatchInput in;
    in.input.path = path;
    in.input.kind = fs::is_directory(path, ec) ? InputSpec::Kind::kImages : InputSpec::Kind::kVideo;
    inputs->push_back(in);
  }
  return true;
}

void NameOutputs(std::vector<BatchInput>* inputs) {
  std::error_code ec;
  // Each input's path, its folders and its name without the extension.
  std::vector<std::vector<std::string>> parts;
  std::vector<std::string> extensions;
  for (const BatchInput& in : *inputs) {
    fs::path p = fs::absolute(in.input.path, ec).lexically_normal();
    if (!p.has_filename()) p = p.parent_path();  // A folder given with a trailing '/'.
    std::string ext;
    if (in.input.kind == InputSpec::Kind::kVideo) {
      ext = p.extension().string();
      p.replace_extension();
    }
    std::vector<std::string> path;
    for (const auto& part : p) {
      if (part != p.root_path()) path.push_back(part.string());
    }
    parts.push_back(path);
    extensions.push_back(ext);
  }
  // The last `depth` parts of the path, '/' as "__", other characters than
  // letters, digits, '.', '-' and '_' as '_'.
  auto name_of = [&](size_t i, size_t depth) {
    const std::vector<std::string>& path = parts[i];
    std::string name;
    for (size_t k = path.size() - std::min(depth, path.size()); k < path.size(); ++k) {
      if (!name.empty()) name += "__";
      name += path[k];
    }
    for (char& c : name) {
      if (!std::isalnum(static_cast<unsigned char>(c)) && c != '.' && c != '-' && c != '_') c = '_';
    }
    if (name.empty() || name[0] == '.') name = "_" + name;
    return name;
  };
  // Every input starts from its file name alone; inputs whose names collide
  // take one more folder each, until none collide or the paths run out.
  std::vector<size_t> depth(inputs->size(), 1);
  for (bool changed = true; changed;) {
    changed = false;
    std::map<std::string, std::vector<size_t>> by_name;
    for (size_t i = 0; i < inputs->size(); ++i) by_name[name_of(i, depth[i])].push_back(i);
    for (const auto& [name, same] : by_name) {
      if (same.size() < 2) continue;
      // Folders cannot tell apart one folder's a.mp4 and a.avi: their extensions will.
      const bool one_path = std::all_of(same.begin(), same.end(), [&](size_t i) { return parts[i] == parts[same[0]]; });
      if (one_path) continue;
      for (size_t i : same) {
        if (depth[i] < parts[i].size()) {
          ++depth[i];
          changed = true;
        }
      }
    }
  }
  std::set<std::string> taken;
  for (size_t i = 0; i < inputs->size(); ++i) {
    const std::string name = name_of(i, depth[i]);
    std::string candidate = name;
    if (taken.count(candidate) && extensions[i].size() > 1) candidate = name + "_" + extensions[i].substr(1);
    for (int n = 2; taken.count(candidate); ++n) candidate = name + "_" + std::to_string(n);
    taken.insert(candidate);
    (*inputs)[i].name = candidate;
  }
}

bool ParseShard(const std::string& text, int* k, int* n, std::string* error) {
  const size_t slash = text.find('/');
  auto digits = [](const std::string& s) {
    return !s.empty() && s.size() <= 6 &&
           std::all_of(s.begin(), s.end(), [](unsigned char c) { return std::isdigit(c); });
  };
  if (slash != std::string::npos && digits(text.substr(0, slash)) && digits(text.substr(slash + 1))) {
    *k = std::stoi(text.substr(0, slash));
    *n = std::stoi(text.substr(slash + 1));
    if (*n >= 1 && *k < *n) return true;
  }
  *error = "--shard=" + text + ": use K/N with 0 <= K < N (K is 0-based, as Slurm's array index)";
  return false;
}

namespace {

// A folder for the outputs that exists and can be written in; false with a
// message naming it.
bool PrepareOutputFolder(const std::string& out_dir, std::string* error) {
  std::error_code ec;
  fs::create_directories(out_dir, ec);
  if (!fs::is_directory(out_dir, ec)) {
    *error = out_dir + ": cannot create the output folder";
    return false;
  }
  const std::string probe = (fs::path(out_dir) / TempPathFor(".write_probe")).string();
  std::ofstream out(probe);
  const bool writable = static_cast<bool>(out << "x");
  out.close();
  std::remove(probe.c_str());
  if (!writable) *error = out_dir + ": cannot write in the output folder";
  return writable;
}

std::vector<BatchInput> ShardOf(const std::vector<BatchInput>& all_inputs, const BatchOptions& options) {
  std::vector<BatchInput> inputs;
  for (size_t i = options.shard_k; i < all_inputs.size(); i += options.shard_n) inputs.push_back(all_inputs[i]);
  return inputs;
}

std::string SummaryPath(const BatchOptions& options) {
  const std::string name = options.shard_n == 1 ? std::string("summary.csv")
                                                : "summary_" + std::to_string(options.shard_k) + "_of_" +
                                                      std::to_string(options.shard_n) + ".csv";
  return (fs::path(options.out_dir) / name).string();
}

// The file names of a set of outputs, for RemoveStaleTemporaries.
void AddNames(std::initializer_list<std::string> paths, std::set<std::string>* names) {
  for (const std::string& p : paths) {
    if (!p.empty()) names->insert(fs::path(p).filename().string());
  }
}

// The order in which the inputs start: the largest first, so that a long
// video does not start last and leave the other cores idle at the end.
std::vector<size_t> LargestFirst(const std::vector<BatchInput>& inputs) {
  std::error_code ec;
  std::vector<size_t> order(inputs.size());
  std::vector<uintmax_t> bytes(inputs.size(), 0);
  for (size_t i = 0; i < inputs.size(); ++i) {
    order[i] = i;
    const InputSpec& in = inputs[i].input;
    if (in.kind == InputSpec::Kind::kImages) {
      for (const auto& entry : fs::directory_iterator(in.path, ec)) {
        bytes[i] += entry.is_regular_file(ec) ? entry.file_size(ec) : 0;
      }
    } else {
      const uintmax_t size = fs::file_size(in.path, ec);
      bytes[i] = ec ? 0 : size;
    }
  }
  std::stable_sort(order.begin(), order.end(), [&](size_t a, size_t b) { return bytes[a] > bytes[b]; });
  return order;
}

// The report of a child that sent none: how it ended.
TrackReport DiedReport(const BatchInput& in, const Running& r, int wait_status, int timeout_s) {
  TrackReport report;
  report.status = kInputCrashed;
  report.message = in.input.Name() + ": the tracking process died";
  if (r.timed_out) {
    report.message = in.input.Name() + ": stopped after " + std::to_string(timeout_s) +
                     " s (--input_timeout_s): the input took too long, or its decoding hung";
  } else if (WIFSIGNALED(wait_status)) {
    report.message +=
        " of signal " + std::to_string(WTERMSIG(wait_status)) + " (" + strsignal(WTERMSIG(wait_status)) + ")";
  } else if (WIFEXITED(wait_status)) {
    report.message += " with status " + std::to_string(WEXITSTATUS(wait_status)) + " and no report";
  }
  return report;
}

// Appends the input's outcome to its log.
void EndLog(const std::string& log_path, const BatchInput& in, const TrackReport& report, double seconds) {
  std::FILE* log = std::fopen(log_path.c_str(), "a");
  if (log == nullptr) return;
  std::string camera;
  if (report.final_camera.pinhole()) {
    char text[96];
    std::snprintf(text, sizeof(text), ", camera %s fx=%.1f fy=%.1f", report.camera_source.c_str(),
                  report.final_camera.fx, report.final_camera.fy);
    camera = text;
  } else if (!report.camera_source.empty()) {
    camera = ", camera " + report.camera_source;
  }
  std::fprintf(log, "%s: %s (status %d), %d frames, tracked %d, %d head losses, %.1f s%s%s%s\n",
               in.input.Name().c_str(), StatusText(report.status).c_str(), report.status, report.frames, report.tracked,
               report.head_losses, seconds, camera.c_str(), report.message.empty() ? "" : ": ", report.message.c_str());
  std::fclose(log);
}

// One batch run over a shard's inputs: the children running, the rows
// finished, the totals. RunBatch's steps are its methods.
class BatchRun {
 public:
  BatchRun(Pipeline* pipeline, std::vector<BatchInput> inputs, const BatchOptions& options)
      : pipeline_(pipeline),
        inputs_(std::move(inputs)),
        options_(options),
        summary_path_(SummaryPath(options)),
        rows_(inputs_.size()),
        done_(inputs_.size(), false),
        parent_(getpid()) {}

  bool empty() const { return inputs_.empty(); }
  const std::string& summary_path() const { return summary_path_; }

  // Removes what an interrupted earlier run left of these inputs' outputs.
  void RemoveLeftovers() const {
    std::set<std::string> names;
    for (const BatchInput& in : inputs_) {
      const Outputs o = OutputsOf(options_, in);
      AddNames({o.csv, o.log, o.result, o.overlay, o.sheet}, &names);
    }
    RemoveStaleTemporaries(options_.out_dir, names);
  }

  // Every input tracked (or skipped as tracked before), `jobs` at a time;
  // false when waiting for the children fails.
  bool RunAll() {
    std::fflush(stdout);
    std::fflush(stderr);
    const std::vector<size_t> order = LargestFirst(inputs_);
    size_t next = 0;
    while (next < inputs_.size() || !running_.empty()) {
      while (static_cast<int>(running_.size()) < options_.jobs && next < inputs_.size()) Start(order[next++]);
      if (running_.empty()) continue;
      if (!WaitForOne()) return false;
    }
    return true;
  }

  // summary.csv: the header and every finished input's row, in input order.
  void WriteSummary() const {
    std::string text = std::string(kSummaryHeader) + "\n";
    for (size_t i = 0; i < inputs_.size(); ++i) {
      if (done_[i]) text += rows_[i].text + "\n";
    }
    std::string error;
    if (!WriteAtomically(summary_path_, text, &error)) std::fprintf(stderr, "batch: %s\n", error.c_str());
  }

  // The counts per status and the time; true when every input is ok.
  bool PrintTotals() const {
    std::map<int, int> by_status;
    for (const Row& row : rows_) ++by_status[row.status];
    const double wall = std::chrono::duration<double>(Clock::now() - start_).count();
    std::printf(
        "batch: %zu inputs (%zu skipped as complete): %d ok, %d bad input, %d no face, %d crashed; %d frames in %.1f "
        "s with %d jobs\n",
        inputs_.size(), skipped_, by_status[kInputOk], by_status[kInputBad], by_status[kInputNoFace],
        by_status[kInputCrashed], frames_, wall, options_.jobs);
    if (finished_ > 0) {
      std::printf(
          "batch: time of the inputs run, summed: %.1f s in their processes (decoding %.1f s, tracking %.1f s, "
          "the rest %.1f s: start, drawing, writing); %.2f input-seconds per wall second\n",
          child_seconds_, decode_seconds_, track_seconds_,
          std::max(0.0, child_seconds_ - decode_seconds_ - track_seconds_), child_seconds_ / std::max(wall, 1e-9));
    }
    std::printf("batch: summary in %s\n", summary_path_.c_str());
    return by_status[kInputOk] == static_cast<int>(inputs_.size());
  }

 private:
  // With --resume, an input whose result was written with the same settings
  // is taken as it is.
  bool Resumed(size_t index) {
    if (!options_.resume) return false;
    Row previous;
    if (!ReadResult(OutputsOf(options_, inputs_[index]).result, &previous) || previous.status == kInputCrashed) {
      return false;
    }
    if (previous.settings != SettingsId(options_.settings)) {
      std::fprintf(stderr, "batch: %s: tracked before with other settings, tracking it again\n",
                   inputs_[index].name.c_str());
      return false;
    }
    rows_[index] = previous;
    done_[index] = true;
    ++skipped_;
    return true;
  }

  // A child process for the input, its report to come through a pipe.
  void Start(size_t index) {
    if (Resumed(index)) return;
    int pipe_fds[2];
    if (pipe(pipe_fds) != 0) {
      std::perror("batch: pipe");
      std::exit(kExitBadInput);
    }
    Running r;
    r.index = index;
    r.log_temp = TempPathFor(OutputsOf(options_, inputs_[index]).log);
    r.start = Clock::now();
    const pid_t pid = fork();
    if (pid < 0) {
      std::perror("batch: fork");
      std::exit(kExitBadInput);
    }
    if (pid == 0) RunChild(inputs_[index], r.log_temp, pipe_fds);
    close(pipe_fds[1]);
    r.report_fd = pipe_fds[0];
    running_[pid] = r;
  }

  // The child: dies with the batch, writes its messages to the log and its
  // report to the pipe, and exits with the input's status.
  [[noreturn]] void RunChild(const BatchInput& in, const std::string& log_temp, const int pipe_fds[2]) {
    prctl(PR_SET_PDEATHSIG, SIGTERM);
    if (getppid() != parent_) _exit(kInputCrashed);
    close(pipe_fds[0]);
    const int log_fd = open(log_temp.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    if (log_fd >= 0) {
      dup2(log_fd, 1);
      dup2(log_fd, 2);
      close(log_fd);
    }
    const Outputs o = OutputsOf(options_, in);
    TrackRequest request = options_.base;
    request.input = in.input;
    request.out_csv = o.csv;
    request.overlay = o.overlay;
    request.contact_sheet = o.sheet;
    request.progress = false;
    if (!options_.start_csv_dir.empty()) {
      request.start_csv = (fs::path(options_.start_csv_dir) / (in.name + ".csv")).string();
    }
    TrackReport report;
    try {
      report = TrackOne(pipeline_, request);
    } catch (const std::exception& e) {
      report.status = kInputBad;
      report.message = in.input.Name() + ": " + e.what();
    }
    std::fflush(stdout);
    std::fflush(stderr);
    const std::string encoded = EncodeReport(report);
    ssize_t written = write(pipe_fds[1], encoded.data(), encoded.size());
    (void)written;
    close(pipe_fds[1]);
    _exit(report.status);
  }

  // Waits for a child to end. Without a time limit, for any child; with
  // one, looks every 50 ms and kills the children that ran over it (a
  // decoder that hangs). False when waiting fails.
  bool WaitForOne() {
    int wait_status = 0;
    const pid_t pid = waitpid(-1, &wait_status, options_.input_timeout_s > 0 ? WNOHANG : 0);
    if (pid < 0) {
      if (errno == EINTR) return true;
      std::perror("batch: waitpid");
      return false;
    }
    if (pid == 0) {
      KillOverdue();
      usleep(50000);
      return true;
    }
    if (running_.count(pid)) Finish(pid, wait_status);
    return true;
  }

  void KillOverdue() {
    for (auto& [child, r] : running_) {
      if (!r.timed_out && std::chrono::duration<double>(Clock::now() - r.start).count() > options_.input_timeout_s) {
        r.timed_out = true;
        kill(child, SIGKILL);
      }
    }
  }

  // A child ended: its report (or how it died), its log and result files,
  // the summary so far, a line on the terminal.
  void Finish(pid_t pid, int wait_status) {
    const Running r = running_[pid];
    running_.erase(pid);
    const BatchInput& in = inputs_[r.index];
    const Outputs o = OutputsOf(options_, in);
    const std::string encoded = ReadAll(r.report_fd);
    close(r.report_fd);
    TrackReport report;
    if (!DecodeReport(encoded, &report)) report = DiedReport(in, r, wait_status, options_.input_timeout_s);
    if (report.status == kInputCrashed) {
      // A killed child leaves its temporary files: removed now, not at the next run.
      std::set<std::string> names;
      AddNames({o.csv, o.overlay, o.sheet}, &names);
      RemoveStaleTemporaries(options_.out_dir, names);
    }
    const double seconds = std::chrono::duration<double>(Clock::now() - r.start).count();
    child_seconds_ += seconds;
    decode_seconds_ += report.decode_ms / 1000.0;
    track_seconds_ += report.tracking_ms / 1000.0;
    frames_ += report.frames;
    EndLog(r.log_temp, in, report, seconds);
    std::string error;
    if (!RenameIntoPlace(r.log_temp, o.log, &error)) std::fprintf(stderr, "batch: %s\n", error.c_str());
    rows_[r.index] = MakeRow(in, report, seconds, options_.settings);
    if (!WriteAtomically(o.result, std::string(kSummaryHeader) + "\n" + rows_[r.index].text + "\n", &error)) {
      std::fprintf(stderr, "batch: %s\n", error.c_str());
    }
    done_[r.index] = true;
    ++finished_;
    WriteSummary();
    PrintFinished(in, report, seconds);
  }

  void PrintFinished(const BatchInput& in, const TrackReport& report, double seconds) const {
    const double elapsed = std::chrono::duration<double>(Clock::now() - start_).count();
    const size_t left = inputs_.size() - finished_ - skipped_;
    const double eta = finished_ > 0 ? elapsed / finished_ * left : 0.0;
    if (report.status == kInputOk) {
      std::fprintf(stderr, "[%zu/%zu] %s: ok, %d frames, tracked %.1f%%, %d head losses, %.1f s; %zu left, ~%d:%02d\n",
                   finished_ + skipped_, inputs_.size(), in.name.c_str(), report.frames,
                   100.0 * report.tracked / std::max(1, report.frames), report.head_losses, seconds, left,
                   static_cast<int>(eta) / 60, static_cast<int>(eta) % 60);
    } else {
      std::fprintf(stderr, "[%zu/%zu] %s: %s (status %d): %s\n", finished_ + skipped_, inputs_.size(),
                   in.name.c_str(), StatusText(report.status).c_str(), report.status, report.message.c_str());
    }
  }

  Pipeline* pipeline_;
  const std::vector<BatchInput> inputs_;
  const BatchOptions& options_;
  const std::string summary_path_;
  std::vector<Row> rows_;
  std::vector<bool> done_;
  std::map<pid_t, Running> running_;
  size_t finished_ = 0, skipped_ = 0;
  double child_seconds_ = 0.0, decode_seconds_ = 0.0, track_seconds_ = 0.0;
  int frames_ = 0;
  const Clock::time_point start_ = Clock::now();
  const pid_t parent_;
};

}  // namespace

int RunBatch(Pipeline* pipeline, const std::vector<BatchInput>& all_inputs, const BatchOptions& options) {
  std::string error;
  if (!PrepareOutputFolder(options.out_dir, &error)) return Fail(kExitBadInput, error);
  BatchRun run(pipeline, ShardOf(all_inputs, options), options);
  if (run.empty()) {
    if (!WriteAtomically(run.summary_path(), std::string(kSummaryHeader) + "\n", &error)) {
      return Fail(kExitBadInput, error);
    }
    std::fprintf(stderr, "batch: shard %d/%d has no input of the %zu\n", options.shard_k, options.shard_n,
                 all_inputs.size());
    return kExitOk;
  }
  run.RemoveLeftovers();
  if (!run.RunAll()) return kExitBadInput;
  run.WriteSummary();
  return run.PrintTotals() ? kExitOk : kExitBadInput;
}

}  // namespace facetrack
