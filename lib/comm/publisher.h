// Publishing on a real-time loop without allocating: lcm-cpp's publish(channel, &msg) encodes into
// a fresh heap buffer every call; a FixedPublisher encodes into a buffer sized once at set-up (with
// room for the lab key's trailer, message_auth.h) and hands the bytes to the bus, which signs them
// in place. A message larger than the buffer is not sent (false), never a resize.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "comm/bus.h"
#include "comm/message_auth.h"

namespace slb::comm {

template <typename Msg>
class FixedPublisher {
 public:
  /// `capacity_bytes`: the largest encoded message this publisher will send.
  FixedPublisher(Bus* bus, std::string channel, std::size_t capacity_bytes)
      : bus_(bus), channel_(std::move(channel)), capacity_(capacity_bytes), buffer_(capacity_bytes + kAuthTrailerBytes) {}
  /// Sized for `example` (fixed-size messages: every message of the type).
  FixedPublisher(Bus* bus, std::string channel, const Msg& example)
      : FixedPublisher(bus, std::move(channel), static_cast<std::size_t>(example.getEncodedSize())) {}

  bool Publish(const Msg& m) {
    const int n = m.getEncodedSize();
    if (n < 0 || static_cast<std::size_t>(n) > capacity_) return false;
    if (m.encode(buffer_.data(), 0, n) != n) return false;
    return bus_->PublishInPlace(channel_, buffer_.data(), static_cast<std::size_t>(n));
  }

 private:
  Bus* bus_;
  std::string channel_;
  std::size_t capacity_;
  std::vector<std::uint8_t> buffer_;
};

}  // namespace slb::comm
