#pragma once

#include <string>
#include <vector>

#include <facetrack/tools/common/frame_source.h>
#include <facetrack/tools/track/track_one.h>
#include <facetrack/trackers/pipeline.h>

namespace facetrack {

// One input of a batch and the name its outputs take in the output folder.
struct BatchInput {
  InputSpec input;
  std::string name;  // <out_dir>/<name>.csv, .log, .result.csv, ...
};

// The inputs of a batch, in the order given: the repeated --video values,
// then the videos of `input_dir` (by extension, in name order), then the
// lines of `input_list` (one path a line; blank lines and lines starting
// with # skipped; a relative path is taken from the list file's folder; a
// folder is a sequence of images). A path given twice is tracked once.
// false with a message for a folder or list that cannot be read or gives no
// input; missing or unreadable inputs themselves fail later, one by one.
bool CollectInputs(const std::vector<std::string>& videos, const std::string& input_dir,
                   const std::string& input_list, std::vector<BatchInput>* inputs, std::string* error);

// Gives each input a name that never collides: its file name without the
// extension, and where two inputs would share one, as many of their folders
// before it as tell them apart ("s1__clip" and "s2__clip"), '/' as "__",
// characters other than letters, digits, '.', '-' and '_' as '_'; a name
// taken already gets the extension appended, then _2, _3, ... An input
// added from another folder renames none of the others unless it shares
// their name. Depends only on the whole list, so every shard of a batch
// names alike.
void NameOutputs(std::vector<BatchInput>* inputs);

// "K/N" with 0 <= K < N: the shard that takes inputs K, K+N, K+2N, ...
bool ParseShard(const std::string& text, int* k, int* n, std::string* error);

struct BatchOptions {
  std::string out_dir;
  int jobs = 1;          // Inputs tracked at once, each in its own process.
  bool resume = false;   // Skip inputs whose outputs are complete.
  int shard_k = 0, shard_n = 1;
  bool overlays = false;        // <name>.overlay.avi per input.
  bool contact_sheets = false;  // <name>.sheet.jpg per input.
  TrackRequest base;            // max_frames, vertices, au_names for every input.
  std::string start_csv_dir;    // Optional: each input starts from the frame 1 of <dir>/<name>.csv (start_csv).
  int input_timeout_s = 0;      // An input's process is killed after this long (status 4); 0: no limit.
  // What decides a result (the tracking flags given, the version), as text:
  // each row's `settings` column is a digest of it, and --resume skips only
  // the inputs tracked with the same.
  std::string settings;
};

// Tracks the shard's inputs (with resume, those without a result of the same
// settings), `jobs` at a time (the largest files first), each in a child process
// forked from this one (a crash or a kill costs that input alone), and
// writes per input <name>.csv (when any frame was read), <name>.log (its
// messages) and <name>.result.csv (its summary row, the last file written:
// its presence marks the input complete), and the run's summary.csv (or
// summary_K_of_N.csv) of all the shard's rows. Prints a line per finished
// input. Returns 0 when every input ended with status 0, 1 otherwise (or
// when the output folder cannot be written).
int RunBatch(Pipeline* pipeline, const std::vector<BatchInput>& inputs, const BatchOptions& options);

}  // namespace facetrack
