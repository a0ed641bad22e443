// facetrack-eval: scores tracked CSVs against ground truth with the measures
// of docs/conventions.md (thesis eq. 49, 50), in the layout of the thesis's
// tables 3 to 9, with a plot per sequence.
//
//   facetrack-eval --tracked=run/ --truth=synth/ --out_md=errors.md --plots_dir=plots/
//   facetrack-eval --tracked=run/ --truth=synth/ --compare=run_no_flow/     # table 9
//   facetrack-eval --tracked=ssm9.csv --truth=ssm9.dat --bu                  # Boston University
//
// Folders are matched by file name: every <name>.csv of --truth needs a
// <name>.csv in --tracked (a missing one counts all frames lost).
// Exit status: 0 done, 1 bad input, 2 bad flags.

#include <gflags/gflags.h>
#include <glog/logging.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <string>

#include <facetrack/tools/common/cli.h>
#include <facetrack/tools/common/csv.h>
#include <facetrack/tools/eval/evaluate.h>
#include <facetrack/tools/eval/plot.h>

DEFINE_string(tracked, "", "A tracked CSV, or a folder of them.");
DEFINE_string(truth, "", "The ground-truth CSV (or Boston .dat with --bu), or a folder of them.");
DEFINE_string(compare, "", "A second tracked CSV or folder on the same truth: prints the difference (table 9).");
DEFINE_string(label, "tracked", "Name of the --tracked run in the comparison table.");
DEFINE_string(compare_label, "compare", "Name of the --compare run in the comparison table.");
DEFINE_bool(bu, false, "The truth is Boston University .dat: rotations only, both re-referenced to frame 1.");
DEFINE_string(bu_signs, "+++", "Signs applied to the Boston pitch, yaw, roll to match the conventions' rx, ry, rz.");
DEFINE_bool(first_frame, false,
            "Shift the tracked series by its error in its first tracked frame, so that the initialisation's placement "
            "error drops out and what remains is what tracking added. (--bu re-references both to frame 1.)");
DEFINE_string(out_md, "", "Also write the Markdown tables here.");
DEFINE_string(out_csv, "", "Also write the per-sequence errors as CSV here.");
DEFINE_string(plots_dir, "", "Write a PNG plot per sequence into this folder.");

namespace {

using facetrack::Fail;
using facetrack::kExitBadFlags;
using facetrack::kExitBadInput;

struct Pair {
  std::string name;
  std::string truth;
  std::string tracked;
};

bool ListPairs(const std::string& tracked, const std::string& truth, std::vector<Pair>* pairs, std::string* error) {
  namespace fs = std::filesystem;
  if (!fs::exists(truth)) {
    *error = truth + ": no such file or folder";
    return false;
  }
  if (!fs::is_directory(truth)) {
    if (!fs::is_regular_file(tracked)) {
      *error = tracked + ": no such file (a file --truth needs a file --tracked)";
      return false;
    }
    pairs->push_back({fs::path(truth).stem().string(), truth, tracked});
    return true;
  }
  if (!fs::is_directory(tracked)) {
    *error = tracked + ": not a folder (a folder --truth needs a folder --tracked)";
    return false;
  }
  for (const auto& entry : fs::directory_iterator(truth)) {
    if (entry.path().extension() != ".csv") continue;
    pairs->push_back(
        {entry.path().stem().string(), entry.path().string(), (fs::path(tracked) / entry.path().filename()).string()});
  }
  std::sort(pairs->begin(), pairs->end(), [](const Pair& a, const Pair& b) { return a.name < b.name; });
  if (pairs->empty()) {
    *error = truth + ": no .csv ground-truth files in the folder";
    return false;
  }
  return true;
}

// Scores every pair; a missing tracked file is a sequence with every frame lost.
bool Score(const std::vector<Pair>& pairs, const std::string& tracked_root, std::vector<facetrack::SequenceErrors>* out,
           bool plots, std::string* error) {
  namespace fs = std::filesystem;
  const double signs[3] = {FLAGS_bu_signs[0] == '-' ? -1.0 : 1.0, FLAGS_bu_signs[1] == '-' ? -1.0 : 1.0,
                           FLAGS_bu_signs[2] == '-' ? -1.0 : 1.0};
  for (const Pair& p : pairs) {
    std::vector<facetrack::TrackingRow> truth, tracked;
    if (FLAGS_bu) {
      if (!facetrack::ReadBostonGroundTruth(p.truth, signs, &truth, error)) return false;
    } else if (!facetrack::ReadTrackingCsv(p.truth, facetrack::TrackedAnimationUnits(), &truth, error)) {
      return false;
    }
    const std::string tracked_path =
        fs::is_directory(tracked_root) ? (fs::path(tracked_root) / (p.name + ".csv")).string() : tracked_root;
    if (fs::exists(tracked_path)) {
      if (!facetrack::ReadTrackingCsv(tracked_path, facetrack::TrackedAnimationUnits(), &tracked, error)) return false;
    } else {
      std::fprintf(stderr, "facetrack-eval: %s: missing, all its frames count as lost\n", tracked_path.c_str());
    }
    if (FLAGS_bu) {
      facetrack::ReferenceToFirstFrame(&truth);
      facetrack::ReferenceToFirstFrame(&tracked);
    } else if (FLAGS_first_frame) {
      facetrack::AlignToTruthAtFirstFrame(truth, &tracked);
    }
    out->push_back(facetrack::Evaluate(p.name, tracked, truth));
    if (plots) {
      const std::string png = (fs::path(FLAGS_plots_dir) / (p.name + ".png")).string();
      if (!cv::imwrite(png, facetrack::PlotSequence(p.name, tracked, truth))) {
        *error = png + ": cannot write the plot";
        return false;
      }
    }
  }
  return true;
}

bool WriteText(const std::string& path, const std::string& text, std::string* error) {
  const std::string temp = facetrack::TempPathFor(path);
  {
    std::ofstream out(temp);
    out << text;
    if (!out) {
      *error = path + ": cannot write";
      return false;
    }
  }
  return facetrack::RenameIntoPlace(temp, path, error);
}

}  // namespace

int main(int argc, char** argv) {
  if (const int status = facetrack::InitTool(
          "Scores tracked CSVs against ground truth.\n  facetrack-eval --tracked=PATH --truth=PATH", &argc, &argv))
    return status;
  if (FLAGS_tracked.empty() || FLAGS_truth.empty()) return Fail(kExitBadFlags, "--tracked and --truth are required");
  if (FLAGS_bu_signs.size() != 3 || FLAGS_bu_signs.find_first_not_of("+-") != std::string::npos) {
    return Fail(kExitBadFlags, "--bu_signs must be three of + and -, e.g. +-+");
  }
  std::string error;
  std::vector<Pair> pairs;
  if (FLAGS_bu && std::filesystem::is_directory(FLAGS_truth)) {
    return Fail(kExitBadFlags, "--bu takes one .dat file as --truth");
  }
  if (!ListPairs(FLAGS_tracked, FLAGS_truth, &pairs, &error)) return Fail(kExitBadInput, error);
  if (!FLAGS_plots_dir.empty()) {
    std::error_code ec;
    std::filesystem::create_directories(FLAGS_plots_dir, ec);
    if (!std::filesystem::is_directory(FLAGS_plots_dir))
      return Fail(kExitBadInput, FLAGS_plots_dir + ": cannot create");
  }
  std::vector<facetrack::SequenceErrors> errors;
  if (!Score(pairs, FLAGS_tracked, &errors, !FLAGS_plots_dir.empty(), &error)) return Fail(kExitBadInput, error);

  std::string md = "## Pose errors, RMS (eq. 49; mean over sequences: eq. 50)\n\n" +
                   facetrack::PoseTableMarkdown(errors, false) + "\n## Pose errors, MAE\n\n" +
                   facetrack::PoseTableMarkdown(errors, true);
  const std::string au = facetrack::AnimationTableMarkdown(errors);
  if (au.find('\n') != au.rfind('\n') && au.size() > 80) md += "\n## Animation units\n\n" + au;
  if (!FLAGS_compare.empty()) {
    std::vector<facetrack::SequenceErrors> other;
    if (!Score(pairs, FLAGS_compare, &other, false, &error)) return Fail(kExitBadInput, error);
    md += "\n## Comparison (table 9)\n\n" +
          facetrack::CompareTableMarkdown(errors, other, FLAGS_label, FLAGS_compare_label);
  }
  std::printf("%s", md.c_str());
  if (!FLAGS_out_md.empty() && !WriteText(FLAGS_out_md, md, &error)) return Fail(kExitBadInput, error);
  if (!FLAGS_out_csv.empty() && !WriteText(FLAGS_out_csv, facetrack::ErrorsCsv(errors), &error)) {
    return Fail(kExitBadInput, error);
  }
  return 0;
}
