// One qhull run (reentrant libqhull_r) with its messages captured instead of printed: freed on
// destruction. Internal to the geometry layer (stable_poses.cc, convex_hull.cc); include only from
// a .cc that links qhull.
#pragma once

#include <cstdio>
#include <cstdlib>
#include <string>

extern "C" {
#include <libqhull_r/qhull_ra.h>
}

namespace bigrasp::detail {

struct QhullRun {
  qhT qh;
  char* buffer = nullptr;
  size_t size = 0;
  FILE* messages = nullptr;  // qhull writes here instead of stderr
  QhullRun() {
    messages = open_memstream(&buffer, &size);
    qh_zero(&qh, messages);
  }
  ~QhullRun() {
    qh_freeqhull(&qh, !qh_ALL);
    int curlong = 0, totlong = 0;
    qh_memfreeshort(&qh, &curlong, &totlong);
    if (messages) std::fclose(messages);
    std::free(buffer);
  }
  QhullRun(const QhullRun&) = delete;
  QhullRun& operator=(const QhullRun&) = delete;
  /// The first line of what qhull wrote (its report continues with option dumps).
  std::string Message() {
    if (!messages) return "";
    std::fflush(messages);
    std::string s = buffer ? std::string(buffer, size) : std::string();
    const size_t eol = s.find('\n');
    return eol == std::string::npos ? s : s.substr(0, eol);
  }
};

}  // namespace bigrasp::detail
