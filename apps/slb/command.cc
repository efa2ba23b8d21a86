#include "command.h"

#include <algorithm>

namespace slb::cli {

namespace {
std::vector<Command>& Registry() {
  static std::vector<Command> commands;
  return commands;
}
}  // namespace

Registrar::Registrar(Command command) {
  auto& r = Registry();
  r.push_back(std::move(command));
  std::sort(r.begin(), r.end(), [](const Command& a, const Command& b) { return a.name < b.name; });
}

const std::vector<Command>& Commands() { return Registry(); }

bool SplitSubcommand(const std::vector<std::string>& args, std::string* sub, std::vector<std::string>* rest) {
  if (args.empty() || args[0] == "--help" || args[0] == "-h") return false;
  *sub = args[0];
  rest->assign(args.begin() + 1, args.end());
  return true;
}

}  // namespace slb::cli
