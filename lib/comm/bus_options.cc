#include "comm/bus_options.h"

namespace slb::comm {

void AddBusOptions(Options& options, BusOptions* bus, BusRole role) {
  const std::string only =
      role == BusRole::kRunner ? "--lab lcm: " : "";  // the runner's virtual lab has no bus
  options
      .Value("lcm-url", &bus->lcm_url, "URL",
             only + "LCM provider URL (empty: udpm://239.255.76.67:7667?ttl=0)")
      .Flag("allow-lcm-ttl", &bus->allow_lcm_ttl,
            "take an --lcm-url with ttl > 0 (refused otherwise: see README, Security and safety)")
      .Value("lab-key", &bus->lab_key.file, "FILE",
             "the lab key file (slb lab keygen; mode 0600; empty: $SLB_LAB_KEY): " + only +
                 "signs and verifies every LCM message")
      .Flag("insecure-no-lab-key", &bus->lab_key.insecure,
            "run without a lab key: messages unauthenticated, anyone on the bus can command the lab (also "
            "SLB_INSECURE_NO_LAB_KEY=1)");
  if (role != BusRole::kLabProcess) return;
  options
      .Value(
          "test-clock-offset", &bus->test_clock_offset_us, "US",
          "tests only: run this process's clock ahead by US microseconds, as another machine's (default 0)")
      .Range(-1e12, 1e12)
      .Value("test-clock-drift", &bus->test_clock_drift_ppm, "PPM",
             "tests only: and drifting by PPM (default 0)")
      .Range(-1000, 1000);
}

std::string ResolveBusKey(const BusOptions& bus) {
  std::string words;
  ResolveLabKey(bus.lab_key, &words);
  return words;
}

}  // namespace slb::comm
