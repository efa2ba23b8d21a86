// What the completeness counters cost the recorder per message: StreamTally::Arrived over one second
// of a Comp trial's messages as the runner hears them (100 Hz motion capture, belt and button, two
// plates at 100 Hz, two arms' status and commands at 1 kHz, the controller's status at 1 kHz: 5500
// messages), in the order they come. `items_per_second` is messages counted per second.
#include <benchmark/benchmark.h>

#include <vector>

#include "lab/stream_tally.h"

namespace slb::lab {
namespace {

struct Message {
  store::Stream stream;
  int index;
  std::int64_t utime;
};

std::vector<Message> OneSecond(std::int64_t t0) {
  std::vector<Message> m;
  for (int ms = 1; ms <= 1000; ++ms) {
    const std::int64_t u = t0 + ms * 1000;
    for (int a = 0; a < 2; ++a) m.push_back({store::Stream::kArmStatus, a, u});
    for (int a = 0; a < 2; ++a) m.push_back({store::Stream::kArmCommand, a, u});
    m.push_back({store::Stream::kController, 0, u});
    if (ms % 10 == 0) {
      m.push_back({store::Stream::kMocap, 0, u});
      for (int p = 0; p < 2; ++p) m.push_back({store::Stream::kForcePlate, p, u});
      m.push_back({store::Stream::kTreadmill, 0, u});
      m.push_back({store::Stream::kButton, 0, u});
    }
  }
  return m;
}

void BM_TallyOneSecondOfACompTrial(benchmark::State& state) {
  const comm::MessageOrigin lab{0x1111222233334444ULL, (std::uint64_t{0x7F000001} << 16) | 50123};
  std::int64_t t0 = 1'000'000'000;
  StreamTally tally;
  tally.Begin(model::Condition::kComp, 2, 2, t0);
  std::int64_t n = 0;
  for (auto _ : state) {
    state.PauseTiming();
    const std::vector<Message> second = OneSecond(t0);
    t0 += 1'000'000;
    state.ResumeTiming();
    for (const Message& m : second) benchmark::DoNotOptimize(tally.Arrived(m.stream, lab, m.index, m.utime));
    n += static_cast<std::int64_t>(second.size());
  }
  state.SetItemsProcessed(n);
}
BENCHMARK(BM_TallyOneSecondOfACompTrial)->Unit(benchmark::kMicrosecond);

}  // namespace
}  // namespace slb::lab

BENCHMARK_MAIN();
