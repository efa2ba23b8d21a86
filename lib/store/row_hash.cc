#include "store/row_hash.h"

#include <xxhash.h>

#include <cstdio>

#include "common/error.h"

namespace slb::store {

std::string StreamDigest::HashHex() const {
  char text[17];
  std::snprintf(text, sizeof text, "%016llx", static_cast<unsigned long long>(xxh3_64));
  return text;
}

bool StreamDigest::ParseHash(const std::string& hex, uint64_t* out) {
  if (hex.size() != 16) return false;
  uint64_t v = 0;
  for (const char c : hex) {
    int d = 0;
    if (c >= '0' && c <= '9') {
      d = c - '0';
    } else if (c >= 'a' && c <= 'f') {
      d = c - 'a' + 10;
    } else {
      return false;
    }
    v = (v << 4) | static_cast<uint64_t>(d);
  }
  *out = v;
  return true;
}

RowHasher::RowHasher() : state_(XXH3_createState()) {
  SLB_DEMAND(state_ != nullptr, "XXH3_createState failed (out of memory)");
  XXH3_64bits_reset(static_cast<XXH3_state_t*>(state_));
}

RowHasher::~RowHasher() { XXH3_freeState(static_cast<XXH3_state_t*>(state_)); }

void RowHasher::Flush() {
  XXH3_64bits_update(static_cast<XXH3_state_t*>(state_), buffer_.data(), used_);
  used_ = 0;
}

StreamDigest RowHasher::Finish() {
  Flush();
  return StreamDigest{rows_, XXH3_64bits_digest(static_cast<XXH3_state_t*>(state_))};
}

}  // namespace slb::store
