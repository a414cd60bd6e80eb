#pragma once
// Test support: a fresh, empty folder per test under the system's temp folder, named after the
// process, the suite and the test (so that tests run in parallel never share one), removed
// afterwards.

#include <unistd.h>

#include <filesystem>
#include <set>
#include <string>

#include <gtest/gtest.h>

namespace stencilref::testing {

/// A GoogleTest fixture that owns dir(), `prefix` naming its tests' folders.
class TempDirTest : public ::testing::Test {
protected:
    explicit TempDirTest(std::string prefix) : m_prefix(std::move(prefix)) {}

    void SetUp() override {
        const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
        m_dir = std::filesystem::temp_directory_path() /
                (m_prefix + "-" + std::to_string(::getpid()) + "-" + info->test_suite_name() + "-" +
                 info->name());
        std::filesystem::remove_all(m_dir);
        std::filesystem::create_directories(m_dir);
    }
    void TearDown() override { std::filesystem::remove_all(m_dir); }

    /// The test's folder.
    const std::filesystem::path& dir() const { return m_dir; }

    /// The names in dir(), sorted.
    std::set<std::string> listing() const {
        std::set<std::string> names;
        for (const auto& entry : std::filesystem::directory_iterator(m_dir))
            names.insert(entry.path().filename().string());
        return names;
    }

private:
    std::string m_prefix;
    std::filesystem::path m_dir;
};

}  // namespace stencilref::testing
