#include "core/version.h"

#include <unistd.h>

#include <ctime>
#include <fstream>

namespace bigrasp {

namespace detail {
extern const char kGitSha[];  // git_sha.cc, generated at build time (cmake/git_sha.cmake)
}

std::string Version() { return BIGRASP_VERSION; }
std::string GitSha() { return detail::kGitSha; }

std::string HostName() {
  char buf[256] = {0};
  if (gethostname(buf, sizeof(buf) - 1) != 0) return "unknown";
  return buf;
}

std::string CpuModel() {
  std::ifstream in("/proc/cpuinfo");
  std::string line;
  while (std::getline(in, line)) {
    if (line.rfind("model name", 0) == 0) {
      const auto pos = line.find(':');
      if (pos != std::string::npos) return line.substr(pos + 2);
    }
  }
  return "unknown";
}

std::string UtcNowIso8601() {
  std::time_t t = std::time(nullptr);
  std::tm tm{};
  gmtime_r(&t, &tm);
  char buf[32];
  std::strftime(buf, sizeof(buf), "%Y-%m-%dT%H:%M:%SZ", &tm);
  return buf;
}

}  // namespace bigrasp
