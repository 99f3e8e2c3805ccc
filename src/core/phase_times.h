// Wall time of named phases, in the order they first ran: the per-object setup profile (plan's
// log line "object X: setup ...", extra.setup_s of run_object_stats, the library bench page).
#pragma once

#include <chrono>
#include <cstdio>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace bigrasp {

class PhaseTimes {
 public:
  /// Adds `seconds` to phase `name` (a new phase goes last).
  void Add(std::string_view name, double seconds) {
    for (auto& [n, s] : phases_) {
      if (n == name) {
        s += seconds;
        return;
      }
    }
    phases_.emplace_back(std::string(name), seconds);
  }
  /// Every phase of `other` added, its own prefix `prefix` + name ("context." + "closing").
  void Merge(const PhaseTimes& other, std::string_view prefix = {}) {
    for (const auto& [n, s] : other.phases_) Add(std::string(prefix) + n, s);
  }
  double Total() const {
    double t = 0.0;
    for (const auto& p : phases_) t += p.second;
    return t;
  }
  const std::vector<std::pair<std::string, double>>& phases() const { return phases_; }

 private:
  std::vector<std::pair<std::string, double>> phases_;
};

/// "load 0.120, repair 0.004, ..." (seconds, 3 decimals), in phase order.
inline std::string FormatPhaseTimes(const PhaseTimes& t) {
  std::string out;
  char buf[32];
  for (const auto& [name, s] : t.phases()) {
    std::snprintf(buf, sizeof buf, " %.3f", s);
    out += (out.empty() ? "" : ", ") + name + buf;
  }
  return out;
}

/// Lap timer: Lap(name) books the wall time since the last lap (or construction) to `name`.
class PhaseClock {
 public:
  explicit PhaseClock(PhaseTimes* out) : out_(out), last_(std::chrono::steady_clock::now()) {}
  void Lap(std::string_view name) {
    const auto now = std::chrono::steady_clock::now();
    out_->Add(name, std::chrono::duration<double>(now - last_).count());
    last_ = now;
  }

 private:
  PhaseTimes* out_;
  std::chrono::steady_clock::time_point last_;
};

}  // namespace bigrasp
