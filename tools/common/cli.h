#pragma once

#include <string>
#include <vector>

namespace facetrack {

// Exit statuses shared by every tool.
inline constexpr int kExitOk = 0;
inline constexpr int kExitBadInput = 1;  // A file is missing, unreadable, malformed or unwritable.
inline constexpr int kExitBadFlags = 2;  // A flag is missing, unknown or out of range.

// Parses the flags, starts glog, and refuses stray positional arguments.
// Returns kExitOk, or the status to exit with after it printed why.
int InitTool(const char* usage, int* argc, char*** argv);

// Every value given for flag `name` (--name=v, --name v, -name=v), in order:
// gflags keeps only the last. Call before InitTool (which consumes argv).
std::vector<std::string> RepeatedFlagValues(int argc, char** argv, const std::string& name);

// Prints "<tool>: message" to stderr and returns status, for `return Fail(...)`.
int Fail(int status, const std::string& message);

// The temporary name beside `path` that a finished output is renamed from.
std::string TempPathFor(const std::string& path);
// Renames temp over path (the last step of every output). false with a message.
bool RenameIntoPlace(const std::string& temp, const std::string& path, std::string* error);

}  // namespace facetrack
