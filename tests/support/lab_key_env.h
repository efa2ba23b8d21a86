// The lab key for the tests that run the lab's processes. A test file that runs the lab as a real
// lab runs holds one `static const LabKeyForTests`: a fresh key (comm/lab_key.h, mode 0600) in a
// directory of its own, named in SLB_LAB_KEY, which every process the test starts inherits, so
// they sign and verify every message; the directory goes with the test process. A test file that
// measures the unauthenticated bus (what a process without a key meets behind the MAC: layout,
// nonces, plausibility) holds one `static const WithoutLabKey` (SLB_INSECURE_NO_LAB_KEY=1).
#pragma once

#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <string>
#include <system_error>

#include "comm/lab_key.h"

namespace slb::testing {

class LabKeyForTests {
 public:
  LabKeyForTests()
      : dir_(std::filesystem::temp_directory_path() / ("slb_lab_key_" + std::to_string(::getpid()))) {
    std::filesystem::remove_all(dir_);
    std::filesystem::create_directories(dir_);
    file_ = (dir_ / "lab.key").string();
    comm::WriteNewLabKey(file_);
    ::setenv("SLB_LAB_KEY", file_.c_str(), 1);
    ::unsetenv("SLB_INSECURE_NO_LAB_KEY");
  }
  ~LabKeyForTests() {
    std::error_code ec;
    std::filesystem::remove_all(dir_, ec);
  }
  LabKeyForTests(const LabKeyForTests&) = delete;
  LabKeyForTests& operator=(const LabKeyForTests&) = delete;
  const std::string& file() const { return file_; }

 private:
  std::filesystem::path dir_;
  std::string file_;
};

struct WithoutLabKey {
  WithoutLabKey() {
    ::unsetenv("SLB_LAB_KEY");
    ::setenv("SLB_INSECURE_NO_LAB_KEY", "1", 1);
  }
};

}  // namespace slb::testing
