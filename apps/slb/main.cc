// slb: the experimenter / analyst command line. See `slb --help`.
#include <cstdio>
#include <exception>
#include <string>
#include <vector>

#include "command.h"
#include "common/error.h"

namespace {
void PrintHelp() {
  std::printf("slb: balance augmentation with supernumerary robotic limbs\n\n"
              "usage: slb <command> [options]   (slb <command> --help for its options)\n\ncommands:\n");
  for (const auto& c : slb::cli::Commands()) std::printf("  %-16s %s\n", c.name.c_str(), c.summary.c_str());
}
}  // namespace

int main(int argc, char** argv) {
  if (argc < 2 || std::string(argv[1]) == "--help" || std::string(argv[1]) == "-h") {
    PrintHelp();
    return argc < 2 ? 2 : 0;
  }
  const std::string name = argv[1];
  for (const auto& c : slb::cli::Commands()) {
    if (c.name != name) continue;
    std::vector<std::string> args(argv + 2, argv + argc);
    try {
      return c.run(args);
    } catch (const slb::Error& e) {
      std::fprintf(stderr, "slb %s: error: %s\n", name.c_str(), e.what());
      return 2;
    } catch (const std::exception& e) {
      std::fprintf(stderr, "slb %s: error: %s\n", name.c_str(), e.what());
      return 1;
    }
  }
  std::fprintf(stderr, "slb: unknown command '%s' (slb --help lists the commands)\n", name.c_str());
  return 2;
}
