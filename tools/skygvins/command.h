#pragma once
// Subcommand registry of the `skygvins` tool. A subcommand file does:
//   namespace { int Run(int argc, char** argv); }
//   SKYGVINS_REGISTER_COMMAND(spp, "single-point positioning from RINEX files", Run);
// argv[0] is the subcommand name. Return the process exit code (0 ok, 2 usage, 1 failure).
#include <string>
#include <vector>

namespace skygvins::tools {

using CommandFn = int (*)(int argc, char** argv);

struct Command {
  std::string name;
  std::string summary;
  CommandFn fn;
};

bool RegisterCommand(const char* name, const char* summary, CommandFn fn);
const std::vector<Command>& Commands();

}  // namespace skygvins::tools

#define SKYGVINS_REGISTER_COMMAND(name, summary, fn) \
  static const bool skygvins_cmd_registered_##name = ::skygvins::tools::RegisterCommand(#name, summary, fn)
