// The bus options every process of the lab takes, declared once: the LCM URL and its ttl check
// (bus_trust.h CheckLcmUrl), the lab key (lab_key.h) and, for slb-lab and slb-controller, the test
// clock skew (common/clock.h SetBusClockSkewForTest). slb-lab, slb-controller and
// `slb session run` add them to their parser with AddBusOptions and resolve the key with
// ResolveBusKey before their start-up line, so the three say and refuse the same things.
#pragma once

#include <string>

#include "comm/lab_key.h"
#include "common/options.h"

namespace slb::comm {

struct BusOptions {
  std::string lcm_url;        // empty: comm::kDefaultLcmUrl
  bool allow_lcm_ttl{false};  // take a udpm URL with ttl > 0 (with a warning); else refused
  LabKeyChoice lab_key;       // --lab-key / --insecure-no-lab-key
  // Tests only: this process's clock as another machine's, ahead by the offset (µs) and drifting
  // (ppm) (--test-clock-offset, --test-clock-drift). The runner's clock is the lab's timeline, so
  // `slb session run` has neither.
  double test_clock_offset_us{0}, test_clock_drift_ppm{0};
};

/// Which of the bus options a command takes: a lab process (slb-lab, slb-controller) all of them;
/// the session runner all but the test clock skew.
enum class BusRole { kLabProcess, kRunner };

/// Adds --lcm-url, --allow-lcm-ttl, --lab-key, --insecure-no-lab-key and (kLabProcess)
/// --test-clock-offset (-1e12 .. 1e12 µs), --test-clock-drift (-1000 .. 1000 ppm) to `options`,
/// their values into *bus (whose values are the defaults).
void AddBusOptions(Options& options, BusOptions* bus, BusRole role);

/// The key check of a process's start, before its start-up line: ResolveLabKey on bus.lab_key
/// (throws slb::Error when there is no key and no insecure flag, or the key file is refused);
/// returns the start-up line's words for the key ("lab key FILE" or kInsecureWords).
std::string ResolveBusKey(const BusOptions& bus);

}  // namespace slb::comm
