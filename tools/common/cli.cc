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

std::vector<std::string> RepeatedFlagValues(int argc, char** argv, const std::string& name) {
  std::vector<std::string> values;
  for (int i = 1; i < argc; ++i) {
    std::string arg = argv[i];
    if (arg == "--") break;
    if (arg.rfind("--", 0) == 0) {
      arg = arg.substr(2);
    } else if (arg.rfind("-", 0) == 0) {
      arg = arg.substr(1);
    } else {
      continue;
    }
    if (arg.rfind(name + "=", 0) == 0) {
      values.push_back(arg.substr(name.size() + 1));
    } else if (arg == name && i + 1 < argc) {
      values.push_back(argv[++i]);
    }
  }
  return values;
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
