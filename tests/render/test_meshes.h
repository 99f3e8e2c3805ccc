// Small meshes for the render tests and demo (kept here so the tests do not depend on other layers'
// generators).
#pragma once

#include <cmath>
#include <fstream>
#include <sstream>
#include <string>

#include "geometry/mesh.h"

namespace bigrasp::render::testing {

/// Axis-aligned box centred at the origin with half extents h, 12 outward CCW triangles.
inline TriangleMesh MakeBox(const Vec3& h) {
  TriangleMesh m;
  for (int i = 0; i < 8; ++i) {
    m.vertices.emplace_back((i & 1) ? h.x() : -h.x(), (i & 2) ? h.y() : -h.y(), (i & 4) ? h.z() : -h.z());
  }
  const int quads[6][4] = {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4}, {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}};
  for (const auto& q : quads) {
    m.triangles.emplace_back(q[0], q[1], q[2]);
    m.triangles.emplace_back(q[0], q[2], q[3]);
  }
  m.source = "box";
  return m;
}

/// Torus around z: major radius R, minor radius r, nu x nv quads.
inline TriangleMesh MakeTorus(double R, double r, int nu, int nv) {
  TriangleMesh m;
  const double kTwoPi = 6.283185307179586;
  for (int i = 0; i < nu; ++i) {
    for (int j = 0; j < nv; ++j) {
      const double u = kTwoPi * i / nu, v = kTwoPi * j / nv;
      m.vertices.emplace_back((R + r * std::cos(v)) * std::cos(u), (R + r * std::cos(v)) * std::sin(u),
                              r * std::sin(v));
    }
  }
  for (int i = 0; i < nu; ++i) {
    for (int j = 0; j < nv; ++j) {
      const int a = i * nv + j, b = ((i + 1) % nu) * nv + j, c = ((i + 1) % nu) * nv + (j + 1) % nv,
                d = i * nv + (j + 1) % nv;
      m.triangles.emplace_back(a, b, c);
      m.triangles.emplace_back(a, c, d);
    }
  }
  m.source = "torus";
  return m;
}

/// Minimal Wavefront OBJ reader (v and f lines; polygons fanned). Empty mesh if unreadable.
inline TriangleMesh LoadObjForDemo(const std::string& path) {
  TriangleMesh m;
  m.source = path;
  std::ifstream in(path);
  std::string line;
  while (std::getline(in, line)) {
    std::istringstream ls(line);
    std::string tag;
    ls >> tag;
    if (tag == "v") {
      Vec3 p;
      ls >> p.x() >> p.y() >> p.z();
      m.vertices.push_back(p);
    } else if (tag == "f") {
      std::vector<int> ids;
      std::string tok;
      while (ls >> tok) ids.push_back(std::stoi(tok.substr(0, tok.find('/'))) - 1);
      for (size_t k = 2; k < ids.size(); ++k) m.triangles.emplace_back(ids[0], ids[k - 1], ids[k]);
    }
  }
  return m;
}

}  // namespace bigrasp::render::testing
