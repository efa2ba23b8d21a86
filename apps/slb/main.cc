// slb: the experimenter / analyst command line. See `slb --help`.
#include <cstdio>
#include <string>
#include <vector>

#include "command.h"
#include "common/error.h"
#include "common/options.h"

namespace {
// The same layout as every command's help (common/options.h): usage, what it does, a table.
void PrintHelp(std::FILE* out) {
  std::fprintf(out, "usage: slb <command> [options]\n\n"
                    "  Balance augmentation with supernumerary robotic limbs: the experimenter's and the\n"
                    "  analyst's commands (slb <command> --help for each one's options).\n\ncommands:\n");
  for (const auto& c : slb::cli::Commands()) std::fprintf(out, "  %-16s %s\n", c.name.c_str(), c.summary.c_str());
  std::fprintf(out, "\noptions:\n  -h, --help        this help\n  --version         the toolkit's version\n");
  std::fprintf(out, "\nexit codes: 0 success, 1 internal error, 2 bad input (argument, file, damaged database or\n"
                    "trial), 3 environment failure (disk full, I/O error, SIGBUS), 128+N ended by signal N\n");
}
}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) {
    PrintHelp(stderr);  // no command: an error, on stderr
    return 2;
  }
  if (std::string(argv[1]) == "--help" || std::string(argv[1]) == "-h") {
    PrintHelp(stdout);
    return 0;
  }
  if (std::string(argv[1]) == "--version") {
    std::printf("%s\n", slb::VersionText().c_str());
    return 0;
  }
  const std::string name = argv[1];
  for (const auto& c : slb::cli::Commands()) {
    if (c.name != name) continue;
    std::vector<std::string> args(argv + 2, argv + argc);
    // --version is the binary's, whatever the command (common/options.h answers it too).
    for (const auto& a : args) {
      if (a == "--version") {
        std::printf("%s\n", slb::VersionText().c_str());
        return 0;
      }
    }
    return slb::RunMain("slb " + name, [&] { return c.run(args); });
  }
  std::fprintf(stderr, "slb: unknown command '%s' (slb --help lists the commands)\n", name.c_str());
  return 2;
}
