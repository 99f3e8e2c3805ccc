// Runs the built CLI (BIGRASP_BINARY_DIR/bigrasp) as a child process, for tests of the tools.
#pragma once

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <fstream>
#include <functional>
#include <sstream>
#include <string>
#include <vector>

namespace bigrasp::test {

/// Path of the built CLI.
inline std::string BigraspBinary() { return std::string(BIGRASP_BINARY_DIR) + "/bigrasp"; }

/// The whole text of a file ("" if it cannot be read), e.g. a child's captured stdout.
inline std::string Slurp(const std::string& path) {
  std::ifstream f(path);
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

/// In a forked child: replaces the process by bigrasp with args; exits 127 if that fails.
[[noreturn]] inline void ExecBigrasp(const std::vector<std::string>& args) {
  const std::string bin = BigraspBinary();
  std::vector<char*> argv;
  argv.push_back(const_cast<char*>(bin.c_str()));
  for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  execv(bin.c_str(), argv.data());
  _exit(127);
}

/// Runs bigrasp with args and waits for it; returns the raw wait status (WIFEXITED / WIFSIGNALED).
/// stdout / stderr go to the files out_path / err_path (truncated) when given, else they are
/// inherited. A child that cannot open them exits 126, one that cannot exec the binary 127.
/// usage (optional) receives the child's resource usage (wait4), e.g. its peak RSS.
inline int RunBigrasp(const std::vector<std::string>& args, const std::string& out_path = "",
                      const std::string& err_path = "", rusage* usage = nullptr) {
  const pid_t pid = fork();
  if (pid == 0) {
    for (const auto& [path, fd] : {std::pair<const std::string&, int>{out_path, 1}, {err_path, 2}}) {
      if (path.empty()) continue;
      const int f = open(path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
      if (f < 0) _exit(126);
      dup2(f, fd);
    }
    ExecBigrasp(args);
  }
  int status = 0;
  rusage ignored{};
  wait4(pid, &status, 0, usage ? usage : &ignored);
  return status;
}

/// A line the child wrote, with its arrival time in seconds since the child was started.
struct TimedLine {
  double t = 0;
  std::string text;
};

struct TimedRun {
  int status = 0;                 ///< raw wait status
  std::vector<TimedLine> err;     ///< stderr lines ('\n' or '\r' ends a line; empty lines dropped)
  std::string out;                ///< all of stdout
};

/// Runs bigrasp with stdout and stderr through pipes, recording when each stderr line arrives.
/// on_err_line (optional) is called for every stderr line as it arrives, with the child's pid (to
/// send it a signal, say). Returns when the child has exited and both pipes are at EOF.
inline TimedRun RunBigraspTimed(const std::vector<std::string>& args,
                                const std::function<void(pid_t, const TimedLine&)>& on_err_line = {}) {
  int out_pipe[2], err_pipe[2];
  if (pipe(out_pipe) != 0 || pipe(err_pipe) != 0) return TimedRun{-1, {}, {}};
  const auto t0 = std::chrono::steady_clock::now();
  const pid_t pid = fork();
  if (pid == 0) {
    dup2(out_pipe[1], 1);
    dup2(err_pipe[1], 2);
    for (int fd : {out_pipe[0], out_pipe[1], err_pipe[0], err_pipe[1]}) close(fd);
    ExecBigrasp(args);
  }
  close(out_pipe[1]);
  close(err_pipe[1]);
  TimedRun run;
  std::string partial;
  auto flush_line = [&](double t) {
    if (partial.empty()) return;
    run.err.push_back(TimedLine{t, partial});
    partial.clear();
    if (on_err_line) on_err_line(pid, run.err.back());
  };
  pollfd fds[2] = {{out_pipe[0], POLLIN, 0}, {err_pipe[0], POLLIN, 0}};
  int open_fds = 2;
  char buf[4096];
  while (open_fds > 0) {
    if (poll(fds, 2, -1) < 0) break;
    for (int k = 0; k < 2; ++k) {
      if (fds[k].fd < 0 || !(fds[k].revents & (POLLIN | POLLHUP | POLLERR))) continue;
      const ssize_t n = read(fds[k].fd, buf, sizeof(buf));
      const double t = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      if (n <= 0) {
        close(fds[k].fd);
        fds[k].fd = -1;
        --open_fds;
        if (k == 1) flush_line(t);
        continue;
      }
      if (k == 0) {
        run.out.append(buf, static_cast<size_t>(n));
        continue;
      }
      for (ssize_t i = 0; i < n; ++i) {
        if (buf[i] == '\n' || buf[i] == '\r') {
          flush_line(t);
        } else {
          partial += buf[i];
        }
      }
    }
  }
  waitpid(pid, &run.status, 0);
  return run;
}

}  // namespace bigrasp::test
