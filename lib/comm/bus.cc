#include "comm/bus.h"

#include <arpa/inet.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <ctime>

#include "common/error.h"

namespace slb::comm {
namespace {

bool ParseInt(const std::string& text, int lo, int hi, int* out) {
  if (text.empty()) return false;
  char* end = nullptr;
  errno = 0;
  const long v = std::strtol(text.c_str(), &end, 10);
  if (errno != 0 || *end != '\0' || v < lo || v > hi) return false;
  *out = static_cast<int>(v);
  return true;
}

std::string Errno(const char* what) { return std::string(what) + ": " + std::strerror(errno); }

}  // namespace

nlohmann::json ToJson(const DatagramCounts& counts) {
  nlohmann::json by_reason = nlohmann::json::object();
  for (int i = 0; i < static_cast<int>(DatagramFault::kCount); ++i) {
    if (counts.faults[i] > 0) by_reason[DatagramFaultKey(static_cast<DatagramFault>(i))] = counts.faults[i];
  }
  return {{"datagrams", counts.datagrams},
          {"messages", counts.messages},
          {"unsubscribed", counts.unsubscribed},
          {"refused", counts.refused()},
          {"refused_by_reason", by_reason}};
}

nlohmann::json ToJson(const TrustCounts& counts) {
  return {{"wrong_sender", counts.wrong_sender},
          {"wrong_session", counts.wrong_session},
          {"wrong_trial", counts.wrong_trial},
          {"replayed", counts.replayed},
          {"bad_time", counts.bad_time}};
}

UdpmAddress ParseUdpmUrl(const std::string& url) {
  constexpr std::string_view kScheme = "udpm://";
  if (url.rfind(kScheme, 0) != 0) throw Error("LCM URL '" + url + "' is not udpm://GROUP:PORT");
  UdpmAddress a;
  const std::size_t q = url.find('?');
  const std::string where = url.substr(kScheme.size(), q == std::string::npos ? std::string::npos : q - kScheme.size());
  if (!where.empty()) {
    const std::size_t colon = where.find(':');
    a.group = where.substr(0, colon);
    if (colon != std::string::npos && !ParseInt(where.substr(colon + 1), 1, 65535, &a.port))
      throw Error("LCM URL '" + url + "': the port is not 1..65535");
  }
  in_addr group{};
  if (inet_pton(AF_INET, a.group.c_str(), &group) != 1 || !IN_MULTICAST(ntohl(group.s_addr)))
    throw Error("LCM URL '" + url + "': '" + a.group + "' is not an IPv4 multicast group");
  for (std::size_t pos = q; pos != std::string::npos && pos < url.size();) {
    const std::size_t next = url.find('&', pos + 1);
    const std::string opt = url.substr(pos + 1, next == std::string::npos ? std::string::npos : next - pos - 1);
    if (opt.rfind("recv_buf_size=", 0) == 0 && !ParseInt(opt.substr(14), 0, 1 << 30, &a.recv_buf_bytes))
      throw Error("LCM URL '" + url + "': recv_buf_size is not a byte count");
    pos = next;
  }
  return a;
}

// A liblcm subscription handing one channel's raw buffers to the bus's dispatch (URLs other than
// udpm://): one per channel, so a message is verified once whatever the number of subscribers.
class Bus::LcmTrampoline {
 public:
  LcmTrampoline(lcm::LCM* lcm, const std::string& channel, Bus* bus) : lcm_(lcm), bus_(bus), channel_(channel) {
    subscription_ = lcm_->subscribe(channel, &LcmTrampoline::OnRaw, this);
  }
  ~LcmTrampoline() {
    if (subscription_ != nullptr) lcm_->unsubscribe(subscription_);
  }
  LcmTrampoline(const LcmTrampoline&) = delete;
  LcmTrampoline& operator=(const LcmTrampoline&) = delete;
  const std::string& channel() const { return channel_; }

 private:
  void OnRaw(const lcm::ReceiveBuffer* rb, const std::string&) {
    bus_->Dispatch(channel_, static_cast<const std::uint8_t*>(rb->data), rb->data_size);
  }
  lcm::LCM* lcm_;
  Bus* bus_;
  std::string channel_;
  lcm::Subscription* subscription_{nullptr};
};

Bus::Bus(const std::string& url, const std::optional<LabKey>& key)
    : url_(url),
      lcm_(url),
      parser_([this](std::string_view c) { return Wanted(c); },
              [this](std::string_view c, const std::uint8_t* d, std::uint32_t n) { Dispatch(c, d, n); },
              [this](DatagramFault f, std::string_view c) { Refuse(f, c); }) {
  if (!lcm_.good()) throw Error("--lcm-url: cannot open LCM at '" + url + "'");
  if (key) auth_ = std::make_unique<MessageAuth>(*key);
  out_.resize(4096);
  if (url.rfind("udpm://", 0) != 0) return;
  const UdpmAddress a = ParseUdpmUrl(url);
  fd_ = socket(AF_INET, SOCK_DGRAM | SOCK_CLOEXEC | SOCK_NONBLOCK, 0);
  if (fd_ < 0) throw Error("--lcm-url '" + url + "': " + Errno("socket"));
  const auto fail = [&](const char* what) {
    const std::string why = Errno(what);
    close(fd_);
    fd_ = -1;
    throw Error("--lcm-url '" + url + "': " + why);
  };
  const int one = 1;
  if (setsockopt(fd_, SOL_SOCKET, SO_REUSEADDR, &one, sizeof one) < 0) fail("SO_REUSEADDR");
  if (setsockopt(fd_, SOL_SOCKET, SO_REUSEPORT, &one, sizeof one) < 0) fail("SO_REUSEPORT");
  const int rcvbuf = a.recv_buf_bytes > 0 ? a.recv_buf_bytes : 2048 * 1024;  // liblcm's default
  setsockopt(fd_, SOL_SOCKET, SO_RCVBUF, &rcvbuf, sizeof rcvbuf);  // the kernel caps it: not an error
  // The kernel's receive time of every datagram (arrival_age_us); without it, ages read 0.
  setsockopt(fd_, SOL_SOCKET, SO_TIMESTAMPNS, &one, sizeof one);
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_addr.s_addr = htonl(INADDR_ANY);
  addr.sin_port = htons(static_cast<std::uint16_t>(a.port));
  if (bind(fd_, reinterpret_cast<const sockaddr*>(&addr), sizeof addr) < 0) fail("bind");
  ip_mreq mreq{};
  inet_pton(AF_INET, a.group.c_str(), &mreq.imr_multiaddr);
  mreq.imr_interface.s_addr = htonl(INADDR_ANY);
  if (setsockopt(fd_, IPPROTO_IP, IP_ADD_MEMBERSHIP, &mreq, sizeof mreq) < 0) fail("IP_ADD_MEMBERSHIP");
  buffer_.resize(65536);  // one more than the largest UDP payload: a larger datagram shows as truncated
}

Bus::~Bus() {
  trampolines_.clear();
  if (fd_ >= 0) close(fd_);
}

void Bus::Subscribe(const std::string& channel, MessageSink* sink) {
  const bool first = !Wanted(channel);
  routes_.push_back({channel, sink});
  if (auth_) auth_->Count(channel);
  if (fd_ < 0 && first) trampolines_.push_back(std::make_unique<LcmTrampoline>(&lcm_, channel, this));
}

void Bus::Unsubscribe(MessageSink* sink) {
  std::erase_if(routes_, [sink](const Route& r) { return r.sink == sink; });
  std::erase_if(trampolines_, [this](const auto& t) { return !Wanted(t->channel()); });
}

bool Bus::Publish(const std::string& channel, const void* data, std::size_t size) {
  if (out_.size() < size + kAuthTrailerBytes) out_.resize(size + kAuthTrailerBytes);
  std::memcpy(out_.data(), data, size);
  return PublishInPlace(channel, out_.data(), size);
}

bool Bus::PublishInPlace(const std::string& channel, std::uint8_t* buffer, std::size_t size) {
  if (auth_) {
    auth_->Sign(channel, buffer, size, buffer + size);
    size += kAuthTrailerBytes;
  }
  return lcm_.publish(channel, buffer, static_cast<unsigned int>(size)) == 0;
}

std::string AddressText(std::uint64_t address) {
  if (address == 0) return "";
  const std::uint64_t ip = address >> 16;
  return std::to_string((ip >> 24) & 0xFF) + "." + std::to_string((ip >> 16) & 0xFF) + "." +
         std::to_string((ip >> 8) & 0xFF) + "." + std::to_string(ip & 0xFF) + ":" +
         std::to_string(address & 0xFFFF);
}

bool Bus::Wanted(std::string_view channel) const {
  return std::any_of(routes_.begin(), routes_.end(), [channel](const Route& r) { return r.channel == channel; });
}

void Bus::Dispatch(std::string_view channel, const std::uint8_t* data, std::uint32_t size) {
  if (auth_) {
    std::size_t payload = 0;
    if (!auth_->Verify(channel, data, size, &payload)) return;  // counted per channel and reason
    size = static_cast<std::uint32_t>(payload);
    origin_.sender_id = auth_->last_sender();
  }
  for (std::size_t i = 0; i < routes_.size(); ++i) {  // by index: a handler may subscribe
    if (routes_[i].channel == channel) routes_[i].sink->Deliver(data, size);
  }
}

void Bus::Refuse(DatagramFault fault, std::string_view channel) {
  if (channel.empty()) return;
  for (std::size_t i = 0; i < routes_.size(); ++i) {
    if (routes_[i].channel == channel) routes_[i].sink->Refuse(fault);
  }
}

int Bus::ReadOne() {
  sockaddr_in from{};
  iovec vec{buffer_.data(), buffer_.size()};
  msghdr msg{};
  msg.msg_name = &from;
  msg.msg_namelen = sizeof from;
  msg.msg_iov = &vec;
  msg.msg_iovlen = 1;
  alignas(cmsghdr) char control[CMSG_SPACE(sizeof(timespec))];
  msg.msg_control = control;
  msg.msg_controllen = sizeof control;
  const ssize_t n = recvmsg(fd_, &msg, MSG_DONTWAIT | MSG_TRUNC);
  if (n < 0) return errno == EAGAIN || errno == EWOULDBLOCK || errno == EINTR ? 0 : -1;
  arrival_age_us_ = 0;
  for (cmsghdr* c = CMSG_FIRSTHDR(&msg); c != nullptr; c = CMSG_NXTHDR(&msg, c)) {
    if (c->cmsg_level != SOL_SOCKET || c->cmsg_type != SCM_TIMESTAMPNS) continue;
    timespec arrived{}, now{};
    std::memcpy(&arrived, CMSG_DATA(c), sizeof arrived);
    clock_gettime(CLOCK_REALTIME, &now);  // the kernel stamps with CLOCK_REALTIME
    const std::int64_t age = (now.tv_sec - arrived.tv_sec) * 1000000LL + (now.tv_nsec - arrived.tv_nsec) / 1000;
    arrival_age_us_ = std::clamp<std::int64_t>(age, 0, kMaxArrivalAgeUs);  // a step of the wall clock: bounded
  }
  // MSG_TRUNC returns the datagram's real length: one larger than the buffer was cut; refuse it
  // (it cannot happen over IPv4, whose largest payload is kMaxUdpPayloadBytes).
  if (static_cast<std::size_t>(n) > kMaxUdpPayloadBytes || (msg.msg_flags & MSG_TRUNC) != 0) {
    parser_.RefuseDatagram(DatagramFault::kOversize);
    return 1;
  }
  const std::uint64_t sender = (std::uint64_t{ntohl(from.sin_addr.s_addr)} << 16) | ntohs(from.sin_port);
  origin_.address = sender;  // a message is dispatched inside Feed, from its last datagram
  parser_.Feed(buffer_.data(), static_cast<std::size_t>(n), sender);
  return 1;
}

int Bus::Handle(int timeout_ms) {
  if (fd_ < 0) return lcm_.handleTimeout(timeout_ms);
  if (timeout_ms > 0) {
    pollfd p{fd_, POLLIN, 0};
    const int r = poll(&p, 1, timeout_ms);
    if (r < 0) return errno == EINTR ? 0 : -1;
    if (r == 0) return 0;
  }
  return ReadOne();
}

int Bus::HandleReady(int max) {
  int handled = 0;
  while (handled < max && Handle(0) > 0) ++handled;
  return handled;
}

}  // namespace slb::comm
