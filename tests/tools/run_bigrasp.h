// Runs the built CLI (BIGRASP_BINARY_DIR/bigrasp) as a child process, for tests of the tools.
#pragma once

#include <fcntl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <string>
#include <vector>

namespace bigrasp::test {

/// Path of the built CLI.
inline std::string BigraspBinary() { return std::string(BIGRASP_BINARY_DIR) + "/bigrasp"; }

/// Runs bigrasp with args and waits for it; returns the raw wait status (WIFEXITED / WIFSIGNALED).
/// stdout / stderr go to the files out_path / err_path (truncated) when given, else they are
/// inherited. A child that cannot open them exits 126, one that cannot exec the binary 127.
inline int RunBigrasp(const std::vector<std::string>& args, const std::string& out_path = "",
                      const std::string& err_path = "") {
  const std::string bin = BigraspBinary();
  const pid_t pid = fork();
  if (pid == 0) {
    for (const auto& [path, fd] : {std::pair<const std::string&, int>{out_path, 1}, {err_path, 2}}) {
      if (path.empty()) continue;
      const int f = open(path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
      if (f < 0) _exit(126);
      dup2(f, fd);
    }
    std::vector<char*> argv;
    argv.push_back(const_cast<char*>(bin.c_str()));
    for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    execv(bin.c_str(), argv.data());
    _exit(127);
  }
  int status = 0;
  waitpid(pid, &status, 0);
  return status;
}

}  // namespace bigrasp::test
