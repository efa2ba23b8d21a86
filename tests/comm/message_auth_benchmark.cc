// The lab key's cost per message (comm/message_auth.h): Sign (the trailer: HMAC-SHA-512-256 over
// the channel name, the payload and the trailer's head) and Verify (the same MAC, a constant-time
// compare, the replay window), for the sizes of the lab's messages: a 1 kHz arm status or command
// (the types' encoded sizes), a controller status, a 40-marker motion-capture frame and a 16 KiB
// message. Run: comm_message_auth_benchmark --benchmark_repetitions=5 --benchmark_report_aggregates_only=true
#include <benchmark/benchmark.h>

#include <cstdint>
#include <memory>
#include <vector>

#include "comm/channels.h"
#include "comm/message_auth.h"
#include "slb_lcm/arm_status_t.hpp"
#include "slb_lcm/controller_status_t.hpp"

namespace slb::comm {
namespace {

LabKey Key() {
  LabKey k;
  for (std::size_t i = 0; i < k.bytes.size(); ++i) k.bytes[i] = static_cast<std::uint8_t>(i * 7 + 1);
  return k;
}

std::size_t SizeOf(int which) {
  switch (which) {
    case 0:
      return static_cast<std::size_t>(slb_lcm::arm_status_t{}.getEncodedSize());
    case 1:
      return static_cast<std::size_t>(slb_lcm::controller_status_t{}.getEncodedSize());
    case 2:
      return 8 + 8 + 8 + 4 + 40 * (4 + 5 + 24 + 1);  // 40 markers: name, position, occluded
    default:
      return 16384;
  }
}

void BM_Sign(benchmark::State& state) {
  MessageAuth auth(Key());
  const std::size_t n = SizeOf(static_cast<int>(state.range(0)));
  std::vector<std::uint8_t> msg(n + kAuthTrailerBytes, 0x5a);
  for (auto _ : state) {
    auth.Sign(kArmStatusChannel, msg.data(), n, msg.data() + n);
    benchmark::DoNotOptimize(msg.data());
  }
  state.counters["payload_bytes"] = static_cast<double>(n);
}

void BM_Verify(benchmark::State& state) {
  const std::size_t n = SizeOf(static_cast<int>(state.range(0)));
  constexpr int kBatch = 4096;  // signed ahead, verified in order (each once: the window takes it)
  MessageAuth signer(Key(), 42);
  std::vector<std::vector<std::uint8_t>> batch(kBatch,
                                               std::vector<std::uint8_t>(n + kAuthTrailerBytes, 0x5a));
  for (auto& m : batch) signer.Sign(kArmStatusChannel, m.data(), n, m.data() + n);
  auto receiver = std::make_unique<MessageAuth>(Key());
  int i = 0;
  std::size_t payload = 0;
  for (auto _ : state) {
    if (i == kBatch) {  // a fresh window for the same batch, off the clock
      state.PauseTiming();
      receiver = std::make_unique<MessageAuth>(Key());
      i = 0;
      state.ResumeTiming();
    }
    const std::vector<std::uint8_t>& m = batch[static_cast<std::size_t>(i++)];
    if (!receiver->Verify(kArmStatusChannel, m.data(), m.size(), &payload)) state.SkipWithError("refused");
    benchmark::DoNotOptimize(payload);
  }
  state.counters["payload_bytes"] = static_cast<double>(n);
}

// 0: arm_status_t, 1: controller_status_t, 2: a 40-marker mocap frame, 3: 16 KiB.
BENCHMARK(BM_Sign)->DenseRange(0, 3)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_Verify)->DenseRange(0, 3)->Unit(benchmark::kMicrosecond);

}  // namespace
}  // namespace slb::comm

BENCHMARK_MAIN();
