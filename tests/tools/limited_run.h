// Runs the built CLI as a child process with an optional file size limit (RLIMIT_FSIZE, what
// `ulimit -f` sets), stdout and stderr through pipes (a pipe is not subject to the limit, so the
// error line survives a limit of 0), and a hang guard: a child still running after `timeout_s` is
// SIGKILLed and reported as timed out. For the disk-full and readers-during-writes tests.
#pragma once

#include <poll.h>
#include <signal.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <sstream>
#include <string>
#include <vector>

#include "tools/run_bigrasp.h"

namespace bigrasp::test {

struct LimitedRun {
  int status = 0;         ///< raw wait status
  bool timed_out = false;  ///< killed by the hang guard
  double seconds = 0;      ///< wall time
  std::string out, err;
  bool Exited(int code) const { return !timed_out && WIFEXITED(status) && WEXITSTATUS(status) == code; }
  /// Non-empty stderr lines.
  std::vector<std::string> ErrLines() const {
    std::vector<std::string> lines;
    std::istringstream in(err);
    for (std::string l; std::getline(in, l);)
      if (!l.empty()) lines.push_back(l);
    return lines;
  }
  std::string Describe() const {
    std::ostringstream os;
    if (timed_out) os << "timed out; ";
    if (WIFEXITED(status)) os << "exit " << WEXITSTATUS(status);
    if (WIFSIGNALED(status)) os << "signal " << WTERMSIG(status);
    os << "; stderr: " << err;
    return os.str();
  }
};

struct LimitOptions {
  long long fsize_limit = -1;  ///< bytes (RLIMIT_FSIZE soft and hard); < 0: none
  bool ignore_sigxfsz = true;  ///< SIG_IGN for SIGXFSZ in the child (writes then fail with EFBIG)
  double timeout_s = 300;      ///< hang guard
};

inline LimitedRun RunBigraspLimited(const std::vector<std::string>& args, const LimitOptions& o = {}) {
  int out_pipe[2], err_pipe[2];
  LimitedRun run;
  if (pipe(out_pipe) != 0 || pipe(err_pipe) != 0) {
    run.status = -1;
    return run;
  }
  const auto t0 = std::chrono::steady_clock::now();
  const pid_t pid = fork();
  if (pid == 0) {
    dup2(out_pipe[1], 1);
    dup2(err_pipe[1], 2);
    for (int fd : {out_pipe[0], out_pipe[1], err_pipe[0], err_pipe[1]}) close(fd);
    signal(SIGXFSZ, o.ignore_sigxfsz ? SIG_IGN : SIG_DFL);
    if (o.fsize_limit >= 0) {
      rlimit lim{static_cast<rlim_t>(o.fsize_limit), static_cast<rlim_t>(o.fsize_limit)};
      if (setrlimit(RLIMIT_FSIZE, &lim) != 0) _exit(125);
    }
    ExecBigrasp(args);
  }
  close(out_pipe[1]);
  close(err_pipe[1]);
  pollfd fds[2] = {{out_pipe[0], POLLIN, 0}, {err_pipe[0], POLLIN, 0}};
  int open_fds = 2;
  char buf[4096];
  auto elapsed = [&] { return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(); };
  while (open_fds > 0) {
    if (elapsed() > o.timeout_s && !run.timed_out) {
      run.timed_out = true;
      kill(pid, SIGKILL);
    }
    if (poll(fds, 2, 200) < 0) break;
    for (int k = 0; k < 2; ++k) {
      if (fds[k].fd < 0 || !(fds[k].revents & (POLLIN | POLLHUP | POLLERR))) continue;
      const ssize_t n = read(fds[k].fd, buf, sizeof(buf));
      if (n <= 0) {
        close(fds[k].fd);
        fds[k].fd = -1;
        --open_fds;
        continue;
      }
      (k == 0 ? run.out : run.err).append(buf, static_cast<size_t>(n));
    }
  }
  waitpid(pid, &run.status, 0);
  run.seconds = elapsed();
  return run;
}

}  // namespace bigrasp::test
