// Publishing on a real-time loop without allocating: lcm-cpp's publish(channel, &msg) encodes into
// a fresh heap buffer every call; a FixedPublisher encodes into a buffer sized once at set-up and
// hands the bytes to LCM. A message larger than the buffer is not sent (false), never a resize.
#pragma once

#include <lcm/lcm-cpp.hpp>

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace slb::comm {

template <typename Msg>
class FixedPublisher {
 public:
  /// `capacity_bytes`: the largest encoded message this publisher will send.
  FixedPublisher(lcm::LCM* lcm, std::string channel, std::size_t capacity_bytes)
      : lcm_(lcm), channel_(std::move(channel)), buffer_(capacity_bytes) {}
  /// Sized for `example` (fixed-size messages: every message of the type).
  FixedPublisher(lcm::LCM* lcm, std::string channel, const Msg& example)
      : FixedPublisher(lcm, std::move(channel), static_cast<std::size_t>(example.getEncodedSize())) {}

  bool Publish(const Msg& m) {
    const int n = m.getEncodedSize();
    if (n < 0 || static_cast<std::size_t>(n) > buffer_.size()) return false;
    if (m.encode(buffer_.data(), 0, n) != n) return false;
    return lcm_->publish(channel_, buffer_.data(), static_cast<unsigned int>(n)) == 0;
  }

 private:
  lcm::LCM* lcm_;
  std::string channel_;
  std::vector<std::uint8_t> buffer_;
};

}  // namespace slb::comm
