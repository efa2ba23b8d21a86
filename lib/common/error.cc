#include "common/error.h"

#include <cstdio>
#include <cstdlib>

namespace slb {

void DemandFailed(const char* condition, const char* file, int line, const char* message) {
  std::fprintf(stderr, "slbalance: internal check failed: %s (%s) at %s:%d\n", condition, message, file,
               line);
  std::abort();
}

}  // namespace slb
