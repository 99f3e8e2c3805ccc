// Random contact sets for the wrench-space tests and the bench_wrench_check runs (one generator, so
// the bench's "seed 0" runs are exactly the unit test's sets): spheres, boxes (coplanar cones),
// near-degenerate sets, two-hand clusters, and lattice boxes (contacts on a 2.5 cm grid, 30 %
// duplicated; bench only). mu 0.2-1; 8 cone edges with probability 0.7, else 4 or 6.
#pragma once

#include <cmath>
#include <cstdint>
#include <vector>

#include <Eigen/Core>

#include "core/rng.h"
#include "core/types.h"
#include "grasp/contact.h"
#include "grasp/wrench_space.h"

namespace bigrasp::testing {

// Agreement of the two exact methods: both compute facet-plane distances to rounding (~1e-14 on
// O(1) coordinates) plus, for the expanding polytope, its plane tolerance kEpaPlaneTolerance
// (1e-12 of the point scale); qhull merges coplanar facets (moving planes by ~1e-13). 1e-9 absolute
// or 1e-7 relative is far above both and far below the gap between distinct facet distances.
constexpr double kAbsTol = 1e-9;
constexpr double kRelTol = 1e-7;
// Sets whose exact epsilon lies this close to the force-closure margin may legitimately get
// different verdicts from two exact methods (the margin is 1e-9, both errors ~1e-12); they are
// counted, not compared.
constexpr double kBoundaryBand = 1e-8;

enum class SetKind { kSphere, kBox, kDegenerate, kTwoHands, kLattice };

inline const char* KindName(SetKind kind) {
  switch (kind) {
    case SetKind::kSphere: return "sphere";
    case SetKind::kBox: return "box";
    case SetKind::kDegenerate: return "near-degenerate";
    case SetKind::kTwoHands: return "two hands";
    case SetKind::kLattice: return "lattice box";
  }
  return "?";
}

inline Contact MakeContact(const Vec3& p, const Vec3& n, int hand) {
  Contact c;
  c.p_O = p;
  c.n_O = n;
  c.hand = hand;
  return c;
}

// Contact on the surface of the box [-a, a] (half sizes), uniformly on a random face.
inline Contact BoxContact(Rng& rng, const Vec3& half, int hand) {
  const int axis = static_cast<int>(rng.UniformInt(3));
  const double sign = rng.Uniform() < 0.5 ? -1.0 : 1.0;
  Vec3 p(rng.Uniform(-half.x(), half.x()), rng.Uniform(-half.y(), half.y()), rng.Uniform(-half.z(), half.z()));
  p[axis] = sign * half[axis];
  return MakeContact(p, sign * Vec3::Unit(axis), hand);
}

struct RandomSet {
  std::vector<Contact> contacts;
  WrenchSpaceOptions options;
  double rho = 0.1;
};

// Set `trial` of kind k from Rng::ForStream(4242 + k + 8 seed, trial): seed 0 = the unit test's sets.
inline RandomSet MakeSet(SetKind kind, uint64_t seed, int trial) {
  Rng rng = Rng::ForStream(4242 + static_cast<int>(kind) + 8 * seed, trial);
  RandomSet set;
  set.options.mu = rng.Uniform(0.2, 1.0);
  const double edge_pick = rng.Uniform();
  set.options.cone_edges = edge_pick < 0.7 ? 8 : (edge_pick < 0.85 ? 4 : 6);
  std::vector<Contact>& c = set.contacts;
  switch (kind) {
    case SetKind::kSphere: {  // 2-16 contacts on a 0.1 m sphere, normals radial
      const int count = 2 + static_cast<int>(rng.UniformInt(15));
      for (int i = 0; i < count; ++i) {
        const Vec3 d = rng.UnitVector();
        c.push_back(MakeContact(0.1 * d, d, i % 2));
      }
      break;
    }
    case SetKind::kBox: {  // 2-16 contacts on a box: many share a face normal (coplanar cones)
      const Vec3 half(rng.Uniform(0.02, 0.1), rng.Uniform(0.02, 0.1), rng.Uniform(0.02, 0.1));
      const int count = 2 + static_cast<int>(rng.UniformInt(15));
      for (int i = 0; i < count; ++i) c.push_back(BoxContact(rng, half, i % 2));
      set.rho = half.norm();
      break;
    }
    case SetKind::kDegenerate: {
      const int variant = static_cast<int>(rng.UniformInt(5));
      if (variant == 0) {  // two contacts (never force closure)
        for (int i = 0; i < 2; ++i) {
          const Vec3 d = rng.UnitVector();
          c.push_back(MakeContact(0.1 * d, d, i));
        }
      } else if (variant == 1) {  // 3-6 coplanar contacts, normals in the plane z = 0
        const int count = 3 + static_cast<int>(rng.UniformInt(4));
        for (int i = 0; i < count; ++i) {
          const double a = rng.Uniform(0, 2 * M_PI);
          const Vec3 d(std::cos(a), std::sin(a), 0.0);
          c.push_back(MakeContact(0.1 * d, d, i % 2));
        }
      } else if (variant == 2) {  // 3-4 contacts on a sphere
        const int count = 3 + static_cast<int>(rng.UniformInt(2));
        for (int i = 0; i < count; ++i) {
          const Vec3 d = rng.UnitVector();
          c.push_back(MakeContact(0.1 * d, (d + 0.2 * rng.UnitVector()).normalized(), i % 2));
        }
      } else if (variant == 3) {  // 3-6 contacts in the plane z = 0 with normals along +-z (a flat pinch)
        const int count = 3 + static_cast<int>(rng.UniformInt(4));
        for (int i = 0; i < count; ++i) {
          const double sign = i % 2 ? 1.0 : -1.0;
          c.push_back(MakeContact(Vec3(rng.Uniform(-0.05, 0.05), rng.Uniform(-0.05, 0.05), 0.0),
                                  Vec3(0, 0, sign), i % 2));
        }
      } else {  // an exact octahedral grasp, scaled and with duplicated contacts
        for (int axis = 0; axis < 3; ++axis)
          for (double sign : {1.0, -1.0}) {
            const Vec3 n = sign * Vec3::Unit(axis);
            c.push_back(MakeContact(0.1 * n, n, 0));
            if (rng.Uniform() < 0.5) c.push_back(MakeContact(0.1 * n, n, 1));
          }
        set.options.cone_edges = 8;
      }
      break;
    }
    case SetKind::kTwoHands: {  // 10-18 contacts: two hands, each a cluster on one side
      const int count = 10 + static_cast<int>(rng.UniformInt(9));
      const Vec3 side = rng.UnitVector();
      for (int i = 0; i < count; ++i) {
        const int hand = i < count / 2 ? 0 : 1;
        const Vec3 centre = hand == 0 ? side : Vec3(-side + 0.6 * rng.UnitVector()).normalized();
        const Vec3 d = (centre + 0.5 * rng.UnitVector()).normalized();
        const double r = 0.1 * rng.Uniform(0.7, 1.0);
        c.push_back(MakeContact(r * d, (d + 0.3 * rng.UnitVector()).normalized(), hand));
      }
      break;
    }
    case SetKind::kLattice: {  // box 5-20 cm per side (multiples of 2.5 cm), contacts on its 2.5 cm grid
      const double g = 0.025;
      Eigen::Vector3i cells;
      for (int k = 0; k < 3; ++k) cells[k] = 2 + 2 * static_cast<int>(rng.UniformInt(4));  // 2, 4, 6, 8 cells
      const Vec3 half = 0.5 * g * cells.cast<double>();
      const int count = 4 + static_cast<int>(rng.UniformInt(13));
      while (static_cast<int>(c.size()) < count) {
        if (!c.empty() && rng.Uniform() < 0.3) {  // a duplicate of an earlier contact
          Contact d = c[rng.UniformInt(c.size())];
          d.hand = static_cast<int>(c.size()) % 2;
          c.push_back(d);
          continue;
        }
        const int axis = static_cast<int>(rng.UniformInt(3));
        const double sign = rng.Uniform() < 0.5 ? -1.0 : 1.0;
        Vec3 p;
        for (int k = 0; k < 3; ++k) p[k] = -half[k] + g * static_cast<double>(rng.UniformInt(cells[k] + 1));
        p[axis] = sign * half[axis];
        c.push_back(MakeContact(p, sign * Vec3::Unit(axis), static_cast<int>(c.size()) % 2));
      }
      set.rho = half.norm();
      break;
    }
  }
  return set;
}

}  // namespace bigrasp::testing
