// Structure checks bigrasp makes on a mesh file before assimp parses it, for inputs that make
// assimp 5.2 (Debian 12) hang or crash instead of reporting an error. Each rule below names the
// input the fuzzer found (tests/fuzz/fuzz_mesh.cc, tests/data/fuzz_regressions/mesh/); the checks
// are cheap (they read the header, at most the whole file once) and accept every well-formed file.
#pragma once

#include <cstdint>
#include <string>

namespace bigrasp {

/// Throws Error "<what>: <rule>" when `path` (extension `ext`, lower case with the dot) is known to
/// be unsafe for assimp:
///  - .ply: the header must begin with the line "ply" and end with an "end_header" line (assimp's
///    PLY reader loops forever, seeking, on a header without one, ASCII or binary).
///  - .dae: the index lists <p>, <h>, <v>, <vcount> hold only digits and white space (assimp's
///    COLLADA reader appends zeros without end, until memory runs out, at any other byte, e.g. a
///    letter in a <p> list).
void CheckMeshFileBeforeParsing(const std::string& path, const std::string& ext, const std::string& what);

}  // namespace bigrasp
