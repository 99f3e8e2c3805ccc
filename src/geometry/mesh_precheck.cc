#include "geometry/mesh_precheck.h"

#include <algorithm>
#include <cctype>
#include <cstring>
#include <fstream>
#include <iterator>
#include <sstream>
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

// The GLB container (glTF 2.0 spec, "Binary glTF Layout"): a 12-byte header (magic "glTF",
// version, total length), then chunks of (uint32 length, uint32 type, data). Every length must fit
// in the file: assimp 5.2 allocates a chunk's declared length before reading it.
void CheckGlbChunks(const std::string& path, uint64_t bytes, const std::string& what) {
  std::ifstream in(path, std::ios::binary);
  unsigned char head[12] = {};
  in.read(reinterpret_cast<char*>(head), sizeof head);
  const auto u32 = [](const unsigned char* p) {
    return static_cast<uint64_t>(p[0]) | static_cast<uint64_t>(p[1]) << 8 | static_cast<uint64_t>(p[2]) << 16 |
           static_cast<uint64_t>(p[3]) << 24;
  };
  if (in.gcount() < 12 || std::memcmp(head, "glTF", 4) != 0) {
    Fail(what, ": not a binary glTF file (no 12-byte header starting with 'glTF')");
  }
  const uint64_t length = u32(head + 8);
  if (length > bytes) {
    Fail(what, ": GLB header says ", length, " bytes but the file has ", bytes, " (truncated or damaged)");
  }
  uint64_t offset = 12;
  for (int chunk = 0; offset + 8 <= length; ++chunk) {
    unsigned char ch[8] = {};
    in.seekg(static_cast<std::streamoff>(offset));
    in.read(reinterpret_cast<char*>(ch), sizeof ch);
    if (in.gcount() < 8) break;
    const uint64_t chunk_length = u32(ch);
    if (offset + 8 + chunk_length > length) {
      Fail(what, ": GLB chunk ", chunk, " at offset ", offset, " declares ", chunk_length, " bytes, past the end of the ",
           length, "-byte file (truncated or damaged)");
    }
    offset += 8 + chunk_length;
  }
}

}  // namespace

void CheckMeshFileBeforeParsing(const std::string& path, const std::string& ext, uint64_t bytes,
                                const std::string& what) {
  if (ext == ".ply") CheckPlyHeader(path, what);
  if (ext == ".dae") CheckColladaIndexLists(path, what);
  if (ext == ".glb") CheckGlbChunks(path, bytes, what);
}

int64_t CountTrianglesBeforeParsing(const std::string& path, const std::string& ext, uint64_t bytes,
                                    const std::string& what) {
  std::ifstream in(path, std::ios::binary);
  if (ext == ".stl") {
    char head[84] = {};
    in.read(head, sizeof head);
    const bool ascii_start = [&] {
      size_t i = 0;
      while (i < static_cast<size_t>(in.gcount()) && std::isspace(static_cast<unsigned char>(head[i]))) ++i;
      return in.gcount() >= 5 && std::strncmp(head + i, "solid", 5) == 0;
    }();
    if (in.gcount() == 84) {
      uint32_t n = 0;
      std::memcpy(&n, head + 80, 4);
      if (84 + 50 * static_cast<uint64_t>(n) == bytes) return n;  // binary, as assimp decides
      if (!ascii_start) {
        Fail(what, ": binary STL header says ", n, " triangles (", 84 + 50 * static_cast<uint64_t>(n),
             " bytes) but the file has ", bytes, " bytes (truncated or not an STL file)");
      }
    } else if (!ascii_start) {
      Fail(what, ": ", bytes, " bytes, shorter than a binary STL header (84 bytes) and not an ASCII STL");
    }
    in.clear();
    in.seekg(0);
  }
  if (ext == ".ply" || ext == ".off") {
    // The header: PLY 'element face N' lines before 'end_header'; OFF the counts after the keyword.
    std::string line;
    int64_t faces = -1;
    bool first = true;
    for (int lines = 0; lines < 1000 && std::getline(in, line); ++lines) {
      std::istringstream ls(line);
      std::string word;
      ls >> word;
      if (ext == ".ply") {
        int64_t n = 0;
        std::string kind;
        if (word == "element" && (ls >> kind >> n) && kind == "face") faces = n;
        if (word == "end_header") break;
        continue;
      }
      if (word.empty() || word[0] == '#') continue;
      if (first && word.size() >= 3 && word.compare(word.size() - 3, 3, "OFF") == 0) {
        first = false;
        if (!(ls >> word)) continue;  // the counts on the next line
      }
      first = false;
      int64_t nv = 0, nf = 0;
      std::istringstream cs(word + " " + std::string(std::istreambuf_iterator<char>(ls), {}));
      if (cs >> nv >> nf) faces = nf;
      break;
    }
    return faces;
  }
  if (ext != ".obj" && ext != ".stl") return -1;
  // OBJ: per 'f' line, its vertex references minus 2; ASCII STL: 'endfacet' keywords.
  int64_t triangles = 0;
  std::vector<char> buf(1 << 20);
  if (ext == ".obj") {
    bool line_start = true, keyword = false, face = false, token = false, continued = false;
    int64_t refs = 0;
    while (in.read(buf.data(), static_cast<std::streamsize>(buf.size())) || in.gcount() > 0) {
      const std::streamsize n = in.gcount();
      for (std::streamsize i = 0; i < n; ++i) {
        const char c = buf[static_cast<size_t>(i)];
        if (c == '\n') {
          token = false;
          if (continued) {  // a backslash at the end of a line continues it
            continued = false;
            continue;
          }
          if (face) triangles += std::max<int64_t>(0, refs - 2);
          line_start = true;
          face = keyword = false;
          continue;
        }
        const bool space = c == ' ' || c == '\t' || c == '\r';
        if (c == '\\') {
          continued = true;
          continue;
        }
        if (!space) continued = false;
        if (line_start) {
          if (space) continue;
          line_start = false;
          face = keyword = c == 'f';
          refs = 0;
          continue;
        }
        if (keyword) {  // 'f' must be the whole first word
          keyword = false;
          if (!space) face = false;
        }
        if (face && !space && !token) ++refs;
        token = !space;
      }
      if (!in) break;
    }
    if (face) triangles += std::max<int64_t>(0, refs - 2);
    return triangles;
  }
  static const char kKey[] = "endfacet";
  size_t matched = 0;
  while (in.read(buf.data(), static_cast<std::streamsize>(buf.size())) || in.gcount() > 0) {
    const std::streamsize n = in.gcount();
    for (std::streamsize i = 0; i < n; ++i) {
      const char c = static_cast<char>(std::tolower(static_cast<unsigned char>(buf[static_cast<size_t>(i)])));
      matched = c == kKey[matched] ? matched + 1 : (c == kKey[0] ? 1 : 0);
      if (matched == sizeof kKey - 1) {
        ++triangles;
        matched = 0;
      }
    }
    if (!in) break;
  }
  return triangles;
}

}  // namespace bigrasp
