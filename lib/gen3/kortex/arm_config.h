// The lab's Kortex arms (a lab config file such as data/lab/gen3_arms.toml): each arm's address
// and ports, the wire settings, and the path of a credentials file. Credentials are read from that
// file only (never from the command line, where `ps` and shell history would show them).
//
//   credentials = "gen3_credentials.toml"   # relative to this file: username = "...", password = "..."
//   [kortex]                                # defaults for every arm; an [[arm]] may override any
//   tcp_port = 10000                        # sessions and configuration
//   udp_port = 10001                        # BaseCyclic at 1 kHz
//   tcp_length_byte_order = "big"           # Kinova's clients (tcp_framing.h); a setting
//   session_inactivity_timeout_ms = 60000   # CreateSessionInfo (Kinova's examples: 60000)
//   connection_inactivity_timeout_ms = 2000 # CreateSessionInfo (Kinova's examples: 2000)
//   connect_timeout_ms = 2000
//   call_timeout_ms = 1000
//   [[arm]]
//   mount = "left"                          # the backpack mount this arm is (data/backpack.toml)
//   address = "192.168.1.10"
//
// Errors name the file, the line and the field; unknown fields are errors (a typo must not
// silently fall back to a default).
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "gen3/kortex/tcp_framing.h"

namespace slb::kortex {

struct ArmConnection {
  std::string mount;    // "left", "right"
  std::string address;  // IPv4
  std::uint16_t tcp_port{10000};
  std::uint16_t udp_port{10001};
  ByteOrder tcp_length_order{kKinovaTcpLengthOrder};
  std::uint32_t session_inactivity_timeout_ms{60000};
  std::uint32_t connection_inactivity_timeout_ms{2000};
  int connect_timeout_ms{2000};
  int call_timeout_ms{1000};
};

struct Credentials {
  std::string username;
  std::string password;
  std::filesystem::path file;  // where they came from (messages)
};

struct LabArms {
  std::filesystem::path file;
  std::filesystem::path credentials_file;  // resolved against the config's folder
  ArmConnection defaults;                  // the [kortex] table (an address-less arm)
  std::vector<ArmConnection> arms;
};

/// Reads a lab config; throws slb::Error naming the file, line and field.
LabArms LoadLabArms(const std::filesystem::path& file);
/// Reads a credentials file (username, password, both non-empty strings). `warning` is set when
/// the file can be read by other users (it should be mode 600).
Credentials LoadCredentials(const std::filesystem::path& file, std::string* warning);
/// The arm of `lab` with this address, or the lab's defaults with the address and ports given.
ArmConnection ConnectionFor(const LabArms& lab, const std::string& address, int tcp_port, int udp_port);

}  // namespace slb::kortex
