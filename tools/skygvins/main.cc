// `skygvins`: the offline command (spp, segment, sim, replay, run, eval, ...).
#include <cstdio>
#include <cstring>
#include <string>

#include "tools/skygvins/command.h"

namespace {
void Usage(FILE* out) {
  std::fprintf(out, "usage: skygvins <command> [options]   (skygvins <command> --help for its options)\n\ncommands:\n");
  for (const auto& c : skygvins::tools::Commands()) std::fprintf(out, "  %-10s %s\n", c.name.c_str(), c.summary.c_str());
}
}  // namespace

int main(int argc, char** argv) {
  if (argc < 2 || !std::strcmp(argv[1], "--help") || !std::strcmp(argv[1], "-h") || !std::strcmp(argv[1], "help")) {
    Usage(argc < 2 ? stderr : stdout);
    return argc < 2 ? 2 : 0;
  }
  for (const auto& c : skygvins::tools::Commands()) {
    if (c.name == argv[1]) return c.fn(argc - 1, argv + 1);
  }
  std::fprintf(stderr, "skygvins: unknown command '%s'\n", argv[1]);
  Usage(stderr);
  return 2;
}
