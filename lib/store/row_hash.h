// The digest of a sample stream (issue 22): the number of rows and XXH3-64 (xxHash 0.8, seed 0, Debian's
// libxxhash) of the rows in their stored order (utime, then rowid), each row encoded as its columns after
// trial_id in the table's order (SCHEMA.md), every value as 8 bytes little-endian: INTEGER as int64, REAL
// as its IEEE-754 binary64 bits, a NULL (an occluded marker's x, y, z) as the one quiet-NaN pattern
// 0x7FF8000000000000.
//
// Why XXH3-64: the digest catches damage (an index page pointing elsewhere, deleted rows, a changed value,
// rows of another trial), not forgery: it is stored in the same file, so anyone who can rewrite the rows
// can rewrite the digest too, and a keyed MAC would need a key the lab does not have (message
// authentication is issue 23's). For damage, a 64-bit hash leaves a chance of 2^-64 that a changed stream
// keeps its digest, and XXH3 hashes tens of GB/s, so verifying every trial a report reads costs little
// next to reading it from SQLite. SHA-256 would cost 20-40 times more for no gain here.
#pragma once

#include <array>
#include <bit>
#include <cstdint>
#include <cstring>
#include <string>

namespace slb::store {

/// A stream's rows as committed or as read.
struct StreamDigest {
  int64_t rows{0};
  uint64_t xxh3_64{0};
  bool operator==(const StreamDigest&) const = default;
  /// 16 lower-case hex digits, as stored in stream_digests.xxh3_64.
  std::string HashHex() const;
  /// Parses 16 hex digits; false when `hex` is not that.
  static bool ParseHash(const std::string& hex, uint64_t* out);
};

/// Streams a row encoding (above) into XXH3-64: Add() every value of a row, EndRow() after each row.
/// The rows are buffered and hashed 4 KiB at a time; the result is the hash of their concatenation.
class RowHasher {
 public:
  RowHasher();
  RowHasher(const RowHasher&) = delete;
  RowHasher& operator=(const RowHasher&) = delete;
  ~RowHasher();

  void Add(int64_t v) { Put(static_cast<uint64_t>(v)); }
  void Add(int v) { Add(static_cast<int64_t>(v)); }
  void Add(bool v) { Add(static_cast<int64_t>(v ? 1 : 0)); }
  /// NaN (a NULL) as the canonical quiet NaN.
  void Add(double v) {
    uint64_t bits = 0x7FF8000000000000ULL;
    if (v == v) std::memcpy(&bits, &v, sizeof bits);
    Put(bits);
  }
  void EndRow() { ++rows_; }
  /// The digest of the rows added so far.
  StreamDigest Finish();

 private:
  void Put(uint64_t word) {
    if (used_ + 8 > buffer_.size()) Flush();
    if constexpr (std::endian::native == std::endian::little) {
      std::memcpy(buffer_.data() + used_, &word, 8);  // already little-endian
      used_ += 8;
    } else {
      for (int i = 0; i < 8; ++i) buffer_[used_++] = static_cast<unsigned char>(word >> (8 * i));
    }
  }
  void Flush();

  void* state_;  // XXH3_state_t
  std::array<unsigned char, 4096> buffer_{};
  std::size_t used_{0};
  int64_t rows_{0};
};

}  // namespace slb::store
