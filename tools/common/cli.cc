#include <facetrack/tools/common/cli.h>

#include <gflags/gflags.h>
#include <glog/logging.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <filesystem>

DECLARE_bool(help);
DECLARE_bool(helpshort);
DECLARE_bool(helpfull);
DECLARE_bool(version);

namespace facetrack {
namespace {

// The tool's own flags (defined under tools/), without glog's and gflags'.
void PrintHelp(const char* usage) {
  std::printf("%s\n\nFlags:\n", usage);
  std::vector<gflags::CommandLineFlagInfo> flags;
  gflags::GetAllFlags(&flags);
  std::sort(flags.begin(), flags.end(), [](const auto& a, const auto& b) { return a.name < b.name; });
  for (const gflags::CommandLineFlagInfo& f : flags) {
    if (f.filename.find("tools/") == std::string::npos) continue;
    const std::string value = f.type == "string" ? "\"" + f.default_value + "\"" : f.default_value;
    std::printf("  --%s: %s (%s, default %s)\n", f.name.c_str(), f.description.c_str(), f.type.c_str(),
                value.c_str());
  }
  std::printf("\n--helpfull adds glog's and gflags' own flags; --version prints the version.\n");
}

// The first flag of argv that is none of the program's (bools also as
// --noname), or empty.
std::string UnknownFlag(int argc, char** argv) {
  for (int i = 1; i < argc; ++i) {
    std::string arg = argv[i];
    if (arg == "--") break;
    if (arg.size() < 2 || arg[0] != '-') continue;
    arg = arg.substr(arg.rfind("--", 0) == 0 ? 2 : 1);
    const std::string name = arg.substr(0, arg.find('='));
    gflags::CommandLineFlagInfo info;
    if (gflags::GetCommandLineFlagInfo(name.c_str(), &info)) continue;
    if (name.rfind("no", 0) == 0 && gflags::GetCommandLineFlagInfo(name.substr(2).c_str(), &info) &&
        info.type == "bool") {
      continue;
    }
    return name;
  }
  return "";
}

}  // namespace

int InitTool(const char* usage, int* argc, char*** argv) {
  gflags::SetUsageMessage(usage);
  gflags::SetVersionString(FACETRACK_VERSION);
  gflags::SetArgv(*argc, const_cast<const char**>(*argv));  // The program's name in messages from here on.
  // gflags exits 1 on an unknown flag; the tools promise 2 for bad flags.
  if (const std::string unknown = UnknownFlag(*argc, *argv); !unknown.empty()) {
    return Fail(kExitBadFlags, "unknown flag --" + unknown + " (--help lists the flags)");
  }
  gflags::ParseCommandLineNonHelpFlags(argc, argv, true);
  // Help and version print to stdout and exit 0 before anything is read or written.
  if (FLAGS_help || FLAGS_helpshort) {
    PrintHelp(usage);
    std::exit(kExitOk);
  }
  if (FLAGS_helpfull) {
    gflags::ShowUsageWithFlags((*argv)[0]);
    std::exit(kExitOk);
  }
  if (FLAGS_version) {
    std::printf("%s %s\n", gflags::ProgramInvocationShortName(), FACETRACK_VERSION);
    std::exit(kExitOk);
  }
  gflags::HandleCommandLineHelpFlags();  // gflags' other help flags (--helpon, --helpmatch, ...).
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
