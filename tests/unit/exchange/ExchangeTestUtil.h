#pragma once
// Helpers shared by the exchange tests: temp files and "the error names all of these" checks.

#include "core/common/Error.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <string>
#include <vector>

namespace qs::exchangetest {

inline std::string dataPath(const std::string& rel) { return std::string(QS_TEST_DATA_DIR) + "/" + rel; }

/// A fresh path in a per-test temporary directory.
inline std::string tempPath(const std::string& file) {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    const std::filesystem::path dir = std::filesystem::temp_directory_path() /
                                      ("qs_exchange_" + std::string(info->test_suite_name()) + "_" + info->name());
    std::filesystem::create_directories(dir);
    const std::filesystem::path p = dir / file;
    std::filesystem::remove(p);
    return p.string();
}

/// f must throw a qs::Error (type E) whose message contains every needle.
template <typename E = Error, typename F>
void expectError(F&& f, const std::vector<std::string>& needles) {
    try {
        f();
        ADD_FAILURE() << "expected an exception containing \"" << (needles.empty() ? "" : needles[0]) << "\"";
    } catch (const E& e) {
        const std::string m = e.what();
        for (const auto& n : needles) EXPECT_NE(m.find(n), std::string::npos) << "missing \"" << n << "\" in: " << m;
    }
}

}  // namespace qs::exchangetest
