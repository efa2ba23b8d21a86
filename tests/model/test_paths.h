// Paths of the data files the model tests read.
#pragma once
#include <filesystem>

namespace slb::model::test {
inline std::filesystem::path Data(const char* rel) { return std::filesystem::path(SLB_TEST_DATA_DIR) / rel; }
}  // namespace slb::model::test
