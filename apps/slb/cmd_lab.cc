// `slb lab keygen --out FILE`: a new lab key (lib/comm/lab_key.h), the secret every process of one
// lab needs (--lab-key FILE or SLB_LAB_KEY) to sign and verify the lab's LCM messages.
#include <cstdio>

#include "comm/lab_key.h"
#include "command.h"
#include "common/options.h"

namespace slb::cli {
namespace {

constexpr const char* kUsage =
    "usage: slb lab keygen --out FILE\n"
    "  (slb lab keygen --help)\n";

int KeygenCommand(const std::vector<std::string>& args) {
  std::string out;
  Options o(
      "slb lab keygen", "--out FILE",
      "Writes a new lab key (32 random bytes from libsodium, as 64 hex digits) to FILE, created with mode\n"
      "0600; an existing FILE is never overwritten. Copy it to every machine of the lab (scp, mode 0600,\n"
      "readable only by the account that runs the lab's processes) and give it to slb-lab,\n"
      "slb-controller, `slb session run --lab lcm` and `slb import lcm` with --lab-key FILE or\n"
      "SLB_LAB_KEY=FILE (README, Security and safety).");
  o.Value("out", &out, "FILE", "the key file to create").Required();
  if (!o.Parse(args)) return 0;
  comm::WriteNewLabKey(out);
  std::printf("lab key written to %s (mode 0600)\n", out.c_str());
  return 0;
}

int Run(const std::vector<std::string>& args) {
  return RunSubcommands(args, "lab", kUsage, {{"keygen", KeygenCommand}});
}

const Registrar kRegistrar(
    {"lab", "the lab network: slb lab keygen (the lab key that authenticates every LCM message)", Run});

}  // namespace
}  // namespace slb::cli
