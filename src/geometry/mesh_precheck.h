// What bigrasp reads from a mesh file before assimp parses it: the triangle count for the cap, and
// structure checks for inputs that make assimp 5.2 (Debian 12) hang or crash instead of reporting an
// error. Each structure rule names the input the fuzzer found (tests/fuzz/fuzz_mesh.cc,
// tests/data/fuzz_regressions/mesh/); both are cheap (they read the header, at most the whole file
// once) and accept every well-formed file.
#pragma once

#include <cstdint>
#include <string>

namespace bigrasp {

/// Throws Error "<what>: <rule>" when `path` (extension `ext`, lower case with the dot, `bytes` long) is known to
/// be unsafe for assimp:
///  - .ply: the header must begin with the line "ply" and end with an "end_header" line (assimp's
///    PLY reader loops forever, seeking, on a header without one, ASCII or binary).
///  - .dae: the index lists <p>, <h>, <v>, <vcount> hold only digits and white space (assimp's
///    COLLADA reader appends zeros without end, until memory runs out, at any other byte, e.g. a
///    letter in a <p> list).
///  - .glb: the header's length and every chunk's length fit in the file (assimp allocates a
///    chunk's declared length, up to 4 GB, before reading it).
void CheckMeshFileBeforeParsing(const std::string& path, const std::string& ext, uint64_t bytes,
                                const std::string& what);

/// Triangle count of `path` (`bytes` long) before assimp parses it, where the format makes it cheap
/// (the triangle cap, MeshLoadOptions::max_triangles, is checked against it): a lower bound (a
/// polygon counts as its triangles when the count is per vertex, as one face otherwise), or -1 when
/// the format does not say (COLLADA, glTF: counted from the parsed scene). Binary STL: its header's
/// count; PLY: 'element face N'; OFF: the counts line; OBJ and ASCII STL: one streaming pass ('f'
/// lines, 'endfacet' keywords; about 0.1 s per 100 MB). Throws Error "<what>: ..." for a binary STL
/// whose size is not the one its header's triangle count gives, or a file shorter than an STL header
/// that is not ASCII STL.
int64_t CountTrianglesBeforeParsing(const std::string& path, const std::string& ext, uint64_t bytes,
                                    const std::string& what);

}  // namespace bigrasp
