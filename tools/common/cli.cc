#include "tools/common/cli.h"

#include <gflags/gflags.h>
#include <glog/logging.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>

namespace facetrack {

int InitTool(const char* usage, int* argc, char*** argv) {
  gflags::SetUsageMessage(usage);
  gflags::ParseCommandLineFlags(argc, argv, true);
  google::InitGoogleLogging((*argv)[0]);
  if (*argc > 1) return Fail(kExitBadFlags, std::string("unexpected argument '") + (*argv)[1] + "'");
  return kExitOk;
}

int Fail(int status, const std::string& message) {
  std::fprintf(stderr, "%s: %s\n", gflags::ProgramInvocationShortName(), message.c_str());
  return status;
}

std::string TempPathFor(const std::string& path) {
  const std::filesystem::path p(path);
  // Keep the extension last: writers such as cv::imwrite pick the format from it.
  return (p.parent_path() / ("." + p.stem().string() + ".tmp" + std::to_string(getpid()) + p.extension().string()))
      .string();
}

bool RenameIntoPlace(const std::string& temp, const std::string& path, std::string* error) {
  std::error_code ec;
  std::filesystem::rename(temp, path, ec);
  if (ec) {
    std::filesystem::remove_all(temp, ec);
    *error = path + ": cannot move the finished output into place: " + ec.message();
    return false;
  }
  return true;
}

}  // namespace facetrack
