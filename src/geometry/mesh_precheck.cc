#include "geometry/mesh_precheck.h"

#include <cctype>
#include <fstream>
#include <vector>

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

// Streams the XML once: the text of every <p>, <h>, <v> and <vcount> element (index lists) must be
// digits and white space. Comments are skipped; a '>' inside an attribute value ends the tag early,
// which at worst skips a check.
void CheckColladaIndexLists(const std::string& path, const std::string& what) {
  enum class State { kText, kTagName, kTag, kIndexTag, kIndexList, kComment };
  State state = State::kText;
  std::string tag, list;
  char prev = 0, prev2 = 0;
  uint64_t offset = 0;
  std::ifstream in(path, std::ios::binary);
  std::vector<char> buf(size_t{1} << 20);
  while (in.read(buf.data(), static_cast<std::streamsize>(buf.size())) || in.gcount() > 0) {
    const std::streamsize n = in.gcount();
    for (std::streamsize i = 0; i < n; ++i, ++offset) {
      const char c = buf[static_cast<size_t>(i)];
      const auto u = static_cast<unsigned char>(c);
      switch (state) {
        case State::kText:
          if (c == '<') {
            state = State::kTagName;
            tag.clear();
          }
          break;
        case State::kTagName:
          if (std::isalnum(u) || c == '_' || c == ':' || c == '/' || c == '!' || c == '-' || c == '?') {
            if (tag.size() < 16) tag += c;
            if (tag == "!--") state = State::kComment;
            break;
          }
          if (tag == "p" || tag == "h" || tag == "v" || tag == "vcount") {
            list = tag;
            state = c == '>' ? State::kIndexList : State::kIndexTag;
          } else {
            state = c == '>' ? State::kText : State::kTag;
          }
          break;
        case State::kTag:
          if (c == '>') state = State::kText;
          break;
        case State::kIndexTag:  // attributes of an index list element; "/>" closes it empty
          if (c == '>') state = prev == '/' ? State::kText : State::kIndexList;
          break;
        case State::kIndexList:
          if (c == '<') {
            state = State::kTagName;
            tag.clear();
          } else if (!std::isdigit(u) && !std::isspace(u)) {
            Fail(what, ": COLLADA <", list, "> index list holds byte ", static_cast<int>(u), " at offset ", offset,
                 "; expected only digits and spaces (malformed file)");
          }
          break;
        case State::kComment:
          if (c == '>' && prev == '-' && prev2 == '-') state = State::kText;
          break;
      }
      prev2 = prev;
      prev = c;
    }
    if (!in) break;
  }
}

}  // namespace

void CheckMeshFileBeforeParsing(const std::string& path, const std::string& ext, const std::string& what) {
  if (ext == ".ply") CheckPlyHeader(path, what);
  if (ext == ".dae") CheckColladaIndexLists(path, what);
}

}  // namespace bigrasp
