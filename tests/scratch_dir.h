#pragma once
// A fresh directory per test under the build tree (scratch/<suite>/<test>),
// removed when the test passes and kept for inspection when it fails.
#include <gtest/gtest.h>

#include <filesystem>

namespace greenbody::testing {

class ScratchDirTest : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    dir_ = std::filesystem::path(GREENBODY_BINARY_DIR) / "test-scratch" / info->test_suite_name() / info->name();
    std::filesystem::remove_all(dir_);
    std::filesystem::create_directories(dir_);
  }
  void TearDown() override {
    if (!HasFailure()) std::filesystem::remove_all(dir_);
  }
  std::filesystem::path dir_;
};

}  // namespace greenbody::testing
