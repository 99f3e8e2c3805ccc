#include "geometry/mesh_precheck.h"

#include <fstream>

#include "core/error.h"

namespace bigrasp {
namespace {

// The line without trailing spaces, tabs and carriage returns.
std::string TrimRight(std::string line) {
  while (!line.empty() && (line.back() == ' ' || line.back() == '\t' || line.back() == '\r')) line.pop_back();
  return line;
}

void CheckPlyHeader(const std::string& path, const std::string& what) {
  std::ifstream in(path, std::ios::binary);
  std::string line;
  if (!std::getline(in, line) || TrimRight(line) != "ply") {
    Fail(what, ": not a PLY file (the first line is not 'ply')");
  }
  while (std::getline(in, line)) {
    if (TrimRight(line) == "end_header") return;
  }
  Fail(what, ": PLY header has no 'end_header' line (truncated or not a PLY file)");
}

}  // namespace

void CheckMeshFileBeforeParsing(const std::string& path, const std::string& ext, const std::string& what) {
  if (ext == ".ply") CheckPlyHeader(path, what);
}

}  // namespace bigrasp
