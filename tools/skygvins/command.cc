#include "tools/skygvins/command.h"

#include <algorithm>

namespace skygvins::tools {
namespace {
std::vector<Command>& Registry() {
  static std::vector<Command> commands;
  return commands;
}
}  // namespace

bool RegisterCommand(const char* name, const char* summary, CommandFn fn) {
  Registry().push_back({name, summary, fn});
  std::sort(Registry().begin(), Registry().end(), [](const Command& a, const Command& b) { return a.name < b.name; });
  return true;
}

const std::vector<Command>& Commands() { return Registry(); }

}  // namespace skygvins::tools
