#pragma once
/// \file CliRunner.h
/// Runs quadscan-cli as a child process for the end-to-end CLI tests. The including test target
/// defines QS_CLI_PATH (the executable, `$<TARGET_FILE:quadscan-cli>`).

#include <gtest/gtest.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <string>
#include <sys/wait.h>
#include <unistd.h>

#ifndef QS_CLI_PATH
#error "define QS_CLI_PATH (the quadscan-cli executable) for this test target"
#endif

namespace qs::test {

struct CliRun {
    int exitCode = -1;  ///< the process's exit status; -1 when it did not exit normally
    std::string out;    ///< stdout
    std::string err;    ///< stderr
};

/// `quadscan-cli ARGS` through the shell (ARGS is shell text: quote paths with spaces).
inline CliRun runCli(const std::string& args) {
    const std::string errFile =
        (std::filesystem::path(testing::TempDir()) / ("qs_cli_stderr_" + std::to_string(::getpid()) + ".txt")).string();
    const std::string cmd = std::string(QS_CLI_PATH) + " " + args + " 2>" + errFile;
    CliRun r;
    FILE* p = ::popen(cmd.c_str(), "r");
    if (!p) return r;
    std::array<char, 4096> buf{};
    std::size_t n;
    while ((n = std::fread(buf.data(), 1, buf.size(), p)) > 0) r.out.append(buf.data(), n);
    const int status = ::pclose(p);
    r.exitCode = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    if (FILE* e = std::fopen(errFile.c_str(), "r")) {
        while ((n = std::fread(buf.data(), 1, buf.size(), e)) > 0) r.err.append(buf.data(), n);
        std::fclose(e);
    }
    std::remove(errFile.c_str());
    return r;
}

}  // namespace qs::test
