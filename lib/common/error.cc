#include "common/error.h"

#include <cstdio>
#include <cstdlib>
#include <exception>

namespace slb {

void DemandFailed(const char* condition, const char* file, int line, const char* message) {
  std::fprintf(stderr, "slbalance: internal check failed: %s (%s) at %s:%d\n", condition, message, file,
               line);
  std::abort();
}

int RunMain(const std::string& name, const std::function<int()>& body) {
  try {
    return body();
  } catch (const Error& e) {
    std::fprintf(stderr, "%s: error: %s\n", name.c_str(), e.what());
    return e.exit_code();
  } catch (const std::exception& e) {
    std::fprintf(stderr, "%s: error: %s\n", name.c_str(), e.what());
    return 1;
  }
}

}  // namespace slb
