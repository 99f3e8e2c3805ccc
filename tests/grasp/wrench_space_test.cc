#include "grasp/wrench_space.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

#include "core/error.h"
#include "core/rng.h"

namespace bigrasp {
namespace {

// ---------------------------------------------------------------------------------------------
// Independent exact reference: brute-force facet enumeration.
// A facet of a 6D polytope spans a hyperplane through 6 affinely independent input points, and a
// hyperplane through input points is a facet plane iff all points lie on one side of it. So
// enumerating all 6-subsets, computing their hyperplane (normal = generalised cross product of the
// 5 difference vectors, via cofactors) and keeping the supporting ones gives every facet plane
// exactly (up to rounding), without qhull. The origin is strictly inside iff the points span 6D
// and every supporting plane has the origin strictly on its inner side; epsilon is the smallest
// such distance. Cost C(N,6) subsets: used for N <= 14 (3003 subsets) and, with the symmetry
// reduction below, for the 48 points of the octahedral grasp.
// ---------------------------------------------------------------------------------------------
struct ExactHull {
  bool full_dimensional = false;
  bool force_closure = false;
  double epsilon = 0.0;
  Vec6 nearest_normal = Vec6::Zero();
};

// Relative size below which a 6-subset is affinely dependent (its cofactor normal vanishes).
constexpr double kDegenerateNormal = 1e-9;
// Side test slack for "all points on one side": rounding of O(1) coordinates, ~1e-15 per product.
constexpr double kSideSlack = 1e-10;

// Considers the hyperplane through w[idx[0..5]]; updates *out.
void ConsiderSubset(const std::vector<Vec6>& w, const int* idx, ExactHull* out) {
  Eigen::Matrix<double, 5, 6> m;
  for (int r = 0; r < 5; ++r) m.row(r) = (w[idx[r + 1]] - w[idx[0]]).transpose();
  Vec6 normal;
  for (int k = 0; k < 6; ++k) {
    Eigen::Matrix<double, 5, 5> minor;
    for (int c = 0, cc = 0; c < 6; ++c)
      if (c != k) minor.col(cc++) = m.col(c);
    normal[k] = ((k % 2) ? -1.0 : 1.0) * minor.determinant();
  }
  const double len = normal.norm();
  if (len < kDegenerateNormal) return;
  out->full_dimensional = true;
  normal /= len;
  const double d = normal.dot(w[idx[0]]);
  double lo = 0.0, hi = 0.0;
  for (const Vec6& p : w) {
    const double s = normal.dot(p) - d;
    lo = std::min(lo, s);
    hi = std::max(hi, s);
    if (lo < -kSideSlack && hi > kSideSlack) return;  // points on both sides: not a facet plane
  }
  // Outward normal: the side without points. Distance of the origin inside = dist.
  const double dist = hi <= kSideSlack ? d : -d;
  const Vec6 outward = hi <= kSideSlack ? normal : Vec6(-normal);
  if (dist < out->epsilon) {
    out->epsilon = dist;
    out->nearest_normal = outward;
  }
}

// Enumerates all 6-subsets whose smallest index is in `first` (all subsets if first is empty).
ExactHull BruteForceHull(const std::vector<Vec6>& w, const std::vector<int>& first = {}) {
  ExactHull out;
  out.epsilon = std::numeric_limits<double>::infinity();
  const int n = static_cast<int>(w.size());
  if (n < 7) {
    out.epsilon = 0;
    return out;
  }
  int idx[6];
  std::vector<int> starts = first;
  if (starts.empty())
    for (int i = 0; i < n; ++i) starts.push_back(i);
  for (int s : starts) {
    // Subsets {s} + 5 others from all points except s (in increasing order).
    std::vector<int> others;
    for (int i = 0; i < n; ++i)
      if (i != s && (!first.empty() || i > s)) others.push_back(i);
    const int m = static_cast<int>(others.size());
    if (m < 5) continue;
    int c[5] = {0, 1, 2, 3, 4};
    while (true) {
      idx[0] = s;
      for (int k = 0; k < 5; ++k) idx[k + 1] = others[c[k]];
      ConsiderSubset(w, idx, &out);
      int k = 4;
      while (k >= 0 && c[k] == m - 5 + k) --k;
      if (k < 0) break;
      ++c[k];
      for (int j = k + 1; j < 5; ++j) c[j] = c[j - 1] + 1;
    }
  }
  out.force_closure = out.full_dimensional && out.epsilon > kForceClosureMargin;
  if (!out.force_closure) out.epsilon = 0.0;
  return out;
}

// Support function h(u) = max_i u . w_i. For a polytope containing the origin, epsilon is the
// minimum of h over unit directions u, so h(u) >= epsilon for every unit u.
double Support(const std::vector<Vec6>& w, const Vec6& u) {
  double h = -std::numeric_limits<double>::infinity();
  for (const Vec6& p : w) h = std::max(h, u.dot(p));
  return h;
}

// A lower bound of epsilon: the hull of a subset of the points lies inside the full hull, so the
// subset's exact (brute-force) epsilon is at most the full set's. The subset: the most extreme point
// along each of +-e_1..e_6 (at most 12) plus the points of largest norm up to `size` (brute force is
// C(size, 6) subsets). 0 when the subset does not hold the origin (then it bounds nothing).
double SubsetEpsilon(const std::vector<Vec6>& w, int size = 14) {
  std::vector<int> pick;
  auto add = [&](int i) {
    if (std::find(pick.begin(), pick.end(), i) == pick.end()) pick.push_back(i);
  };
  for (int k = 0; k < 6; ++k) {
    for (double sign : {1.0, -1.0}) {
      int best = 0;
      for (int i = 1; i < static_cast<int>(w.size()); ++i)
        if (sign * w[i][k] > sign * w[best][k]) best = i;
      add(best);
    }
  }
  std::vector<int> by_norm(w.size());
  for (size_t i = 0; i < w.size(); ++i) by_norm[i] = static_cast<int>(i);
  std::sort(by_norm.begin(), by_norm.end(), [&](int a, int b) { return w[a].norm() > w[b].norm(); });
  for (int i : by_norm) {
    if (static_cast<int>(pick.size()) >= size) break;
    add(i);
  }
  std::vector<Vec6> sub;
  for (int i : pick) sub.push_back(w[i]);
  return BruteForceHull(sub).epsilon;
}

std::vector<Contact> OctahedralContacts(double radius) {
  std::vector<Contact> contacts;
  for (int axis = 0; axis < 3; ++axis)
    for (double sign : {1.0, -1.0}) {
      Contact c;
      c.n_O = sign * Vec3::Unit(axis);
      c.p_O = radius * c.n_O;
      c.hand = static_cast<int>(contacts.size() % 2);
      contacts.push_back(c);
    }
  return contacts;
}

// The octahedral grasp's wrenches built independently of the library: contact n = +-e_a on the unit
// sphere, tangents = the other two axes, 8 unit edges at 45 degree steps, rho = 1, c = 0.
std::vector<Vec6> OctahedralWrenchesByHand(double mu) {
  const double alpha = std::atan(mu);
  std::vector<Vec6> w;
  for (int axis = 0; axis < 3; ++axis)
    for (double sign : {1.0, -1.0}) {
      const Vec3 n = sign * Vec3::Unit(axis);
      const Vec3 t1 = Vec3::Unit((axis + 1) % 3), t2 = Vec3::Unit((axis + 2) % 3);
      for (int j = 0; j < 8; ++j) {
        const double th = j * M_PI / 4;
        const Vec3 f = -std::cos(alpha) * n + std::sin(alpha) * (std::cos(th) * t1 + std::sin(th) * t2);
        Vec6 x;
        x << f, n.cross(f);
        w.push_back(x);
      }
    }
  return w;
}

// Tolerance between qhull's facet distances and the brute-force reference: both are rounding-level
// (~1e-15) computations on O(1) coordinates; qhull's merging of coplanar facets moves hyperplanes
// by at most its premerge centrum radius, ~1e-13 here. 1e-9 leaves ample room and still catches
// any wrong facet (distinct facet distances differ by >> 1e-9).
constexpr double kEpsilonTol = 1e-9;

// Every known-answer and property test runs with both methods (WrenchMethod): the expanding
// polytope (default) and qhull's full hull (reference).
class WrenchSpaceMethodTest : public testing::TestWithParam<WrenchMethod> {
 protected:
  WrenchSpaceOptions Opt() const {
    WrenchSpaceOptions options;
    options.method = GetParam();
    return options;
  }
};

TEST_P(WrenchSpaceMethodTest, OctahedralGraspMatchesExactReference) {
  const double mu = 0.5;
  const std::vector<Contact> contacts = OctahedralContacts(1.0);
  WrenchSpaceOptions options = Opt();  // mu 0.5, 8 edges
  ASSERT_EQ(options.mu, mu);
  ASSERT_EQ(options.cone_edges, 8);

  // The library's wrenches are the same set as the hand-built ones (any order).
  std::vector<Vec6> lib;
  BuildContactWrenches(contacts, Vec3::Zero(), 1.0, options, &lib);
  const std::vector<Vec6> hand = OctahedralWrenchesByHand(mu);
  ASSERT_EQ(lib.size(), hand.size());
  for (const Vec6& h : hand) {
    double best = 1e9;
    for (const Vec6& l : lib) best = std::min(best, (h - l).norm());
    EXPECT_LT(best, 1e-12);
  }

  WrenchSpaceWorkspace ws;
  const WrenchSpaceResult r = EvaluateGraspWrenchSpace(contacts, Vec3::Zero(), 1.0, options, &ws);
  EXPECT_TRUE(r.force_closure);
  EXPECT_EQ(r.num_wrenches, 48);
  EXPECT_GT(r.num_facets, 0);
  EXPECT_GT(r.volume, 0.0);
  WrenchSpaceOptions no_volume = Opt();
  no_volume.compute_volume = false;
  const WrenchSpaceResult rv = EvaluateGraspWrenchSpace(contacts, Vec3::Zero(), 1.0, no_volume, &ws);
  EXPECT_EQ(rv.volume, 0.0);
  EXPECT_EQ(rv.epsilon, r.epsilon);

  // Exact reference by facet enumeration. Symmetry reduction: the wrench set is invariant under
  // the 48 orthogonal maps (f, t) -> (S f, det(S) S t), S in the octahedral group O_h (S maps
  // contacts to contacts and axis-aligned tangent edges to edges; (Sp) x (Sf) = det(S) S (p x f)),
  // and these maps preserve distances to the origin. The stabiliser of contact +x (C4v) maps its
  // edges onto two orbits {0, 90, 180, 270 deg} and {45, 135, 225, 315 deg}. Every facet contains
  // some point, so some facet of each facet orbit contains point 0 (edge 0 deg) or point 1
  // (edge 45 deg) of contact +x: enumerating the subsets through points 0 and 1 finds the minimum.
  static const ExactHull exact = BruteForceHull(hand, {0, 1});  // shared by both methods' runs
  ASSERT_TRUE(exact.force_closure);
  EXPECT_NEAR(r.epsilon, exact.epsilon, kEpsilonTol);

  // Analytic cross-checks of the exact value. With alpha = atan(mu), s = sin(alpha):
  //  * Pure torque direction u = (0, e_x): only the tangential parts make torque, and the largest
  //    x-torque of any edge is s (contact +-y or +-z, edge along the remaining axis), so
  //    epsilon <= h(u) = s = 1/sqrt(5) = 0.4472.
  //  * Pure torque u = (0, (1,1,1)/sqrt(3)): contact +x gives torque s (cos th e_z - sin th e_y), whose
  //    largest component along (1,1,1)/sqrt(3) is s sqrt(2/3) at th = -45 deg (likewise for all
  //    contacts), so epsilon <= s sqrt(2/3) = 0.3651.
  //  * The minimising direction found by the enumeration has support exactly epsilon.
  // Result: the enumeration's nearest facet IS the cube-diagonal pure-torque plane, so
  //    epsilon = sin(atan(mu)) * sqrt(2/3)  (= sqrt(2/15) = 0.365148 for mu = 0.5):
  // the upper bound above is attained, and the exhaustive enumeration shows no facet is closer.
  const double s = std::sin(std::atan(mu));
  Vec6 u_x;
  u_x << 0, 0, 0, 1, 0, 0;
  Vec6 u_111;
  u_111 << 0, 0, 0, 1, 1, 1;
  u_111.normalize();
  EXPECT_NEAR(Support(hand, u_x), s, 1e-12);
  EXPECT_NEAR(Support(hand, u_111), s * std::sqrt(2.0 / 3.0), 1e-12);
  EXPECT_LE(exact.epsilon, s * std::sqrt(2.0 / 3.0) + 1e-12);
  EXPECT_NEAR(Support(hand, exact.nearest_normal), exact.epsilon, 1e-12);
  EXPECT_NEAR(r.epsilon, s * std::sqrt(2.0 / 3.0), kEpsilonTol);
  // ... and its normal is a pure torque along a cube diagonal (+-1, +-1, +-1)/sqrt(3).
  EXPECT_LT(exact.nearest_normal.head<3>().norm(), 1e-9);
  for (int k = 3; k < 6; ++k) EXPECT_NEAR(std::abs(exact.nearest_normal[k]), 1 / std::sqrt(3.0), 1e-9);
  std::ostringstream normal;
  normal.precision(12);
  normal << exact.nearest_normal.transpose();
  RecordProperty("epsilon", std::to_string(r.epsilon));
  RecordProperty("nearest_normal", normal.str());
}

TEST_P(WrenchSpaceMethodTest, HullOfCubeAndCrossPolytopeMatchesClosedForm) {
  // 6D cube [-1, 1]^6: facets x_k = +-1 at distance 1, volume 2^6 = 64.
  std::vector<Vec6> cube;
  for (int m = 0; m < 64; ++m) {
    Vec6 x;
    for (int k = 0; k < 6; ++k) x[k] = (m >> k) & 1 ? 1.0 : -1.0;
    cube.push_back(x);
  }
  WrenchSpaceWorkspace ws;
  const WrenchSpaceResult rc = EvaluateWrenchHull(cube, Opt(), &ws);
  EXPECT_TRUE(rc.force_closure);
  EXPECT_NEAR(rc.epsilon, 1.0, 1e-12);
  EXPECT_NEAR(rc.volume, 64.0, 1e-9);
  // Cross-polytope conv(+-e_k): facets sum_k s_k x_k = 1 at distance 1/sqrt(6), volume 2^6/6!.
  std::vector<Vec6> cross;
  for (int k = 0; k < 6; ++k)
    for (double s : {1.0, -1.0}) cross.push_back(s * Vec6::Unit(k));
  const WrenchSpaceResult rx = EvaluateWrenchHull(cross, Opt(), &ws);
  EXPECT_TRUE(rx.force_closure);
  EXPECT_NEAR(rx.epsilon, 1.0 / std::sqrt(6.0), 1e-12);
  EXPECT_NEAR(rx.volume, 64.0 / 720.0, 1e-12);
  if (GetParam() == WrenchMethod::kQhull) {
    EXPECT_EQ(rx.num_facets, 64);  // the expanding polytope builds only part of the hull
  }
  // Shifted so that the origin is outside: not force closure, same volume.
  for (Vec6& x : cross) x[0] += 1.5;
  const WrenchSpaceResult ro = EvaluateWrenchHull(cross, Opt(), &ws);
  EXPECT_FALSE(ro.force_closure);
  EXPECT_EQ(ro.epsilon, 0.0);
  EXPECT_NEAR(ro.volume, 64.0 / 720.0, 1e-12);
}

TEST_P(WrenchSpaceMethodTest, TwoPointContactsAreNotForceClosure) {
  // Antipodal pinch: two frictional point contacts can never resist torque about their common
  // axis (no torsional friction), so the wrench set lies in a 5D subspace.
  std::vector<Contact> contacts(2);
  contacts[0].p_O = Vec3(0.05, 0, 0);
  contacts[0].n_O = Vec3(1, 0, 0);
  contacts[1].p_O = Vec3(-0.05, 0, 0);
  contacts[1].n_O = Vec3(-1, 0, 0);
  WrenchSpaceWorkspace ws;
  for (double mu : {0.3, 0.5, 1.0}) {
    WrenchSpaceOptions options = Opt();
    options.mu = mu;
    const WrenchSpaceResult r = EvaluateGraspWrenchSpace(contacts, Vec3::Zero(), 0.05, options, &ws);
    EXPECT_FALSE(r.force_closure);
    EXPECT_EQ(r.epsilon, 0.0);
    EXPECT_EQ(r.num_wrenches, 16);
  }
  // Non-antipodal pair: full-dimensional hull (in general) but the origin is not inside.
  contacts[1].p_O = Vec3(-0.03, 0.04, 0.0);
  contacts[1].n_O = contacts[1].p_O.normalized();
  const WrenchSpaceResult r = EvaluateGraspWrenchSpace(contacts, Vec3::Zero(), 0.05, Opt(), &ws);
  EXPECT_FALSE(r.force_closure);
  EXPECT_EQ(r.epsilon, 0.0);
}

TEST_P(WrenchSpaceMethodTest, DegenerateInputsDoNotCrash) {
  WrenchSpaceWorkspace ws;
  // No contacts, one contact.
  EXPECT_FALSE(EvaluateGraspWrenchSpace({}, Vec3::Zero(), 1.0, Opt(), &ws).force_closure);
  std::vector<Contact> one(1);
  one[0].p_O = Vec3(0, 0, 1);
  one[0].n_O = Vec3(0, 0, 1);
  const WrenchSpaceResult r1 = EvaluateGraspWrenchSpace(one, Vec3::Zero(), 1.0, Opt(), &ws);
  EXPECT_FALSE(r1.force_closure);
  EXPECT_EQ(r1.num_wrenches, 8);
  EXPECT_EQ(r1.volume, 0.0);
  // Frictionless contacts: one wrench each; 6 of them span at most 6 points -> no 6D hull.
  WrenchSpaceOptions frictionless = Opt();
  frictionless.mu = 0.0;
  const WrenchSpaceResult r0 = EvaluateGraspWrenchSpace(OctahedralContacts(1.0), Vec3::Zero(), 1.0, frictionless, &ws);
  EXPECT_FALSE(r0.force_closure);
  EXPECT_EQ(r0.num_wrenches, 6);
  // Points in a 5D subspace (last coordinate zero): caught by the flatness pre-check. Also a set
  // flat only to ~1e-7: either answer must be "not force closure" or a tiny epsilon.
  Rng rng(7);
  std::vector<Vec6> flat;
  for (int i = 0; i < 40; ++i) {
    Vec6 w;
    for (int k = 0; k < 5; ++k) w[k] = rng.Uniform(-1, 1);
    w[5] = 0.0;
    flat.push_back(w);
  }
  const WrenchSpaceResult rf = EvaluateWrenchHull(flat, Opt(), &ws);
  EXPECT_FALSE(rf.force_closure);
  EXPECT_EQ(rf.epsilon, 0.0);
  EXPECT_EQ(rf.volume, 0.0);
  for (Vec6& w : flat) w[5] = 1e-7 * rng.Uniform(-1, 1);
  const WrenchSpaceResult rn = EvaluateWrenchHull(flat, Opt(), &ws);
  EXPECT_LE(rn.epsilon, 1e-7);
  // Duplicated points (all identical): flat.
  std::vector<Vec6> same(20, Vec6::Constant(0.3));
  EXPECT_FALSE(EvaluateWrenchHull(same, Opt(), &ws).force_closure);
  // Non-finite points must not crash either (they are flat or rejected by qhull).
  std::vector<Vec6> bad = OctahedralWrenchesByHand(0.5);
  bad[3][2] = std::numeric_limits<double>::quiet_NaN();
  const WrenchSpaceResult rb = EvaluateWrenchHull(bad, Opt(), &ws);
  EXPECT_FALSE(rb.force_closure);
}

TEST_P(WrenchSpaceMethodTest, NearlyFlatSetsAreQuietAndHaveTinyEpsilon) {
  // Flat to 1e-6 in one coordinate: passes the flatness pre-check, so qhull builds a thin hull.
  // Whatever qhull reports goes to the workspace, never to stderr; epsilon is bounded by the
  // thickness.
  Rng rng(11);
  std::vector<Vec6> w;
  for (int i = 0; i < 30; ++i) {
    Vec6 x;
    for (int k = 0; k < 5; ++k) x[k] = rng.Uniform(-1, 1);
    x[5] = 1e-6 * rng.Uniform(-1, 1);
    w.push_back(x);
  }
  WrenchSpaceWorkspace ws;
  testing::internal::CaptureStderr();
  const WrenchSpaceResult r = EvaluateWrenchHull(w, Opt(), &ws);
  const WrenchSpaceResult r2 = EvaluateGraspWrenchSpace(OctahedralContacts(1.0), Vec3::Zero(), 1.0, Opt(), &ws);
  const std::string printed = testing::internal::GetCapturedStderr();
  EXPECT_EQ(printed, "");
  EXPECT_LE(r.epsilon, 1e-6);
  // From below: the brute-force epsilon of all 30 points (C(30, 6) hyperplanes; a 14-point subset
  // does not hold the origin here, so its bound would be 0). kEpsilonTol covers both sides' rounding.
  const double lower = SubsetEpsilon(w, 30);
  std::printf("nearly flat set: epsilon %.3g, subset lower bound %.3g\n", r.epsilon, lower);
  EXPECT_GE(r.epsilon, lower - kEpsilonTol);
  EXPECT_TRUE(r2.force_closure);
}

TEST(WrenchSpaceTest, BadArgumentsThrowWithMessage) {
  const std::vector<Contact> contacts = OctahedralContacts(1.0);
  try {
    EvaluateGraspWrenchSpace(contacts, Vec3::Zero(), 0.0, {}, nullptr);
    FAIL() << "expected bigrasp::Error";
  } catch (const Error& e) {
    EXPECT_EQ(std::string(e.what()), "wrench space: torque scale rho = 0; expected > 0");
  }
  WrenchSpaceOptions options;
  options.cone_edges = 2;
  EXPECT_THROW(EvaluateGraspWrenchSpace(contacts, Vec3::Zero(), 1.0, options, nullptr), Error);
  options = {};
  options.mu = -1;
  EXPECT_THROW(EvaluateGraspWrenchSpace(contacts, Vec3::Zero(), 1.0, options, nullptr), Error);
  std::vector<Contact> zero = contacts;
  zero[2].n_O = Vec3::Zero();
  try {
    EvaluateGraspWrenchSpace(zero, Vec3::Zero(), 1.0, {}, nullptr);
    FAIL() << "expected bigrasp::Error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("contact 2 has normal"), std::string::npos) << e.what();
  }
}

// Random contacts on an ellipsoid-like blob around c (normals = the radial direction tilted a bit).
std::vector<Contact> RandomContacts(Rng& rng, int count, const Vec3& c_O, double radius) {
  std::vector<Contact> contacts;
  for (int i = 0; i < count; ++i) {
    Contact k;
    const Vec3 d = rng.UnitVector();
    k.p_O = c_O + radius * rng.Uniform(0.6, 1.0) * d;
    k.n_O = (d + 0.3 * rng.UnitVector()).normalized();
    k.hand = i % 2;
    contacts.push_back(k);
  }
  return contacts;
}

TEST_P(WrenchSpaceMethodTest, InvariantUnderMovingObjectAndContactsTogether) {
  Rng rng(3);
  WrenchSpaceWorkspace ws;
  int closures = 0;
  for (int trial = 0; trial < 30; ++trial) {
    const Vec3 c_O(rng.Uniform(-0.1, 0.1), rng.Uniform(-0.1, 0.1), rng.Uniform(-0.1, 0.1));
    const std::vector<Contact> contacts = RandomContacts(rng, 6, c_O, 0.08);
    const WrenchSpaceResult base = EvaluateGraspWrenchSpace(contacts, c_O, 0.08, Opt(), &ws);
    closures += base.force_closure;

    // Translation: c and all p move together; the wrenches are identical up to rounding.
    const Vec3 shift(rng.Uniform(-2, 2), rng.Uniform(-2, 2), rng.Uniform(-2, 2));
    std::vector<Contact> moved = contacts;
    for (Contact& k : moved) k.p_O += shift;
    const WrenchSpaceResult t = EvaluateGraspWrenchSpace(moved, c_O + shift, 0.08, Opt(), &ws);
    EXPECT_EQ(t.force_closure, base.force_closure);
    EXPECT_NEAR(t.epsilon, base.epsilon, kEpsilonTol);
    EXPECT_NEAR(t.volume, base.volume, 1e-9 * std::max(1.0, base.volume));

    // Rotation of the wrench points by the orthogonal map diag(R, R): the hull is rotated, so the
    // facet distances are exactly preserved.
    const Mat3 R = rng.UniformRotation().toRotationMatrix();
    std::vector<Vec6> w;
    BuildContactWrenches(contacts, c_O, 0.08, {}, &w);
    for (Vec6& x : w) {
      const Vec3 f = R * x.head<3>(), tq = R * x.tail<3>();
      x << f, tq;
    }
    const WrenchSpaceResult rw = EvaluateWrenchHull(w, Opt(), &ws);
    EXPECT_EQ(rw.force_closure, base.force_closure);
    EXPECT_NEAR(rw.epsilon, base.epsilon, kEpsilonTol);

    // Rotating the contacts themselves also rotates the friction cones, but the cone edges' phase
    // about each normal comes from TangentBasis(), which cannot rotate along (no continuous
    // tangent field on the sphere). The circular cone is exactly invariant; with k edges each
    // polygonal cone lies between the circular cones of tangential radius sin(alpha) cos(pi/k)
    // and sin(alpha), so epsilon can change by about 1 - cos(pi/k) relative: 1.9% for k = 16
    // (k = 64 would give 0.12% but its 384-point 6D hulls take seconds each). Check with k = 16
    // and a 4% relative tolerance (twice the bound; plus an absolute floor near the closure
    // boundary where epsilon ~ 0).
    WrenchSpaceOptions fine = Opt();
    fine.cone_edges = 16;
    if (trial >= 8) continue;  // fine cones make big hulls; 8 trials suffice
    std::vector<Contact> rotated = contacts;
    const Vec3 o(0.3, -0.2, 0.5);  // rotate about an arbitrary point o
    for (Contact& k : rotated) {
      k.p_O = o + R * (k.p_O - o);
      k.n_O = R * k.n_O;
    }
    const WrenchSpaceResult a = EvaluateGraspWrenchSpace(contacts, c_O, 0.08, fine, &ws);
    const WrenchSpaceResult b = EvaluateGraspWrenchSpace(rotated, o + R * (c_O - o), 0.08, fine, &ws);
    EXPECT_NEAR(a.epsilon, b.epsilon, 0.04 * a.epsilon + 2e-3);
  }
  EXPECT_GT(closures, 3);  // the set must exercise force-closure grasps
}

TEST_P(WrenchSpaceMethodTest, AgreesWithBruteForceFacetsOn1000RandomContactSets) {
  // Small sets (7..14 points) so that the C(N,6) facet enumeration stays cheap: 2-4 contacts with
  // 3-6 cone edges and mu in [0.3, 1.2].
  WrenchSpaceWorkspace ws;
  int closures = 0, non_closures = 0, checked = 0;
  for (int trial = 0; trial < 1000; ++trial) {
    Rng rng = Rng::ForStream(2024, trial);
    int count = 0, edges = 0;
    do {
      count = 2 + static_cast<int>(rng.UniformInt(3));
      edges = 3 + static_cast<int>(rng.UniformInt(4));
    } while (count * edges < 7 || count * edges > 14);
    WrenchSpaceOptions options = Opt();
    options.cone_edges = edges;
    options.mu = rng.Uniform(0.3, 1.2);
    const Vec3 c_O(rng.Uniform(-1, 1), rng.Uniform(-1, 1), rng.Uniform(-1, 1));
    const std::vector<Contact> contacts = RandomContacts(rng, count, c_O, 0.1);
    std::vector<Vec6> w;
    BuildContactWrenches(contacts, c_O, 0.1, options, &w);
    const WrenchSpaceResult r = EvaluateWrenchHull(w, options, &ws);
    const ExactHull exact = BruteForceHull(w);
    // Near the boundary (epsilon ~ margin) the two may legitimately disagree on closure.
    if (exact.force_closure && exact.epsilon < 1e-7) continue;
    ++checked;
    ASSERT_EQ(r.force_closure, exact.force_closure) << "trial " << trial << " exact eps " << exact.epsilon;
    EXPECT_NEAR(r.epsilon, exact.epsilon, kEpsilonTol) << "trial " << trial;
    (r.force_closure ? closures : non_closures)++;
  }
  EXPECT_GT(checked, 990);
  EXPECT_GT(closures, 50);
  EXPECT_GT(non_closures, 50);
  RecordProperty("closures", closures);
}

TEST_P(WrenchSpaceMethodTest, SupportFunctionBoundsOnLargeSets) {
  // For bimanual-sized sets (8-16 contacts x 8 edges), brute force is too slow; check the exact
  // property that every direction's support value is >= epsilon (epsilon = min_u h(u)), and that
  // a non-force-closure hull has a direction with h(u) <= 0 reachable by local descent... The
  // latter needs an optimiser; here: for a force-closure result, h(u) > 0 for all sampled u.
  WrenchSpaceWorkspace ws;
  int bounded = 0;  // trials whose subset lower bound is positive (not trivially 0)
  for (int trial = 0; trial < 30; ++trial) {
    Rng rng = Rng::ForStream(99, trial);
    const int count = 8 + static_cast<int>(rng.UniformInt(9));
    const std::vector<Contact> contacts = RandomContacts(rng, count, Vec3::Zero(), 0.1);
    std::vector<Vec6> w;
    BuildContactWrenches(contacts, Vec3::Zero(), 0.1, {}, &w);
    const WrenchSpaceResult r = EvaluateWrenchHull(w, Opt(), &ws);
    double min_h = std::numeric_limits<double>::infinity();
    for (int k = 0; k < 2000; ++k) {
      Vec6 u;
      for (int j = 0; j < 6; ++j) u[j] = rng.Normal();
      u.normalize();
      min_h = std::min(min_h, Support(w, u));
    }
    EXPECT_GE(min_h, r.epsilon - 1e-12) << "trial " << trial;
    // From below: the exact epsilon of a 14-point subset (its hull lies inside the full one).
    const double lower = SubsetEpsilon(w);
    EXPECT_GE(r.epsilon, lower - kEpsilonTol) << "trial " << trial;
    if (lower > 0) ++bounded;
    if (r.force_closure) {
      EXPECT_GT(min_h, 0.0);
    }
  }
  std::printf("large sets: %d / 30 with a positive subset lower bound\n", bounded);
}

// Two palms pressed on the two flat faces of a wheel (a grasp the planner stored on the shared
// car_wheel for the zoo's sliding-jaw robot): the contacts lie in two parallel planes, and qhull's
// facet merging failed on them (QH6347 "wide merge"), which the re-check then reported as "not in
// force closure". qhull now retries with the input joggled (QJ); both methods give the epsilon an
// independent projected-subgradient search of min_u max_i u.w_i finds (0.01358).
TEST_P(WrenchSpaceMethodTest, TwoPalmsOnParallelFacesAreForceClosureWithEitherMethod) {
  const double d[8][7] = {
      {0, -0.10820117592811584, 0.06089956685900688, 5.376526246436697e-07, 2.687054063699179e-07, 2.173637270175277e-08, -1.0},
      {0, -0.12020117044448853, 0.09089956432580948, 5.350802894099616e-07, 2.687054063699179e-07, 2.173637270175277e-08, -1.0},
      {0, -0.12020117789506912, 0.06089956685900688, 5.344281817087904e-07, 2.687054063699179e-07, 2.173637270175277e-08, -1.0},
      {0, -0.10820117592811584, 0.09089956432580948, 5.234035711509932e-07, 1.426034970108958e-07, -1.426030138418355e-07, -1.0},
      {1, -0.07138192653656006, 0.02938194014132023, 0.16115841269493103, 0, 0, 1},
      {1, 0.042618073523044586, -0.0006180574418976903, 0.16115841269493103, 0, 0, 1},
      {1, 0.042618073523044586, 0.029381942003965378, 0.16115841269493103, 0, 0, 1},
      {1, -0.07138192653656006, -0.0006180604686960578, 0.16115841269493103, 0, 0, 1}};
  std::vector<Contact> contacts;
  for (const auto& r : d) {
    Contact c;
    c.hand = static_cast<int>(r[0]);
    c.p_O = Vec3(r[1], r[2], r[3]);
    c.n_O = Vec3(r[4], r[5], r[6]).normalized();
    contacts.push_back(c);
  }
  const Vec3 com(-5.3465840501544615e-09, -4.760134921296538e-09, 0.08057948342438959);
  const double rho = 0.22902878545123312;
  WrenchSpaceWorkspace ws;
  const WrenchSpaceResult r = EvaluateGraspWrenchSpace(contacts, com, rho, Opt(), &ws);
  EXPECT_TRUE(r.force_closure);
  EXPECT_NEAR(r.epsilon, 0.0135784, 1e-6);
  // Independently: no sampled direction has a smaller support value, and descent from many
  // directions reaches epsilon from above.
  std::vector<Vec6> w;
  BuildContactWrenches(contacts, com, rho, {}, &w);
  Rng rng = Rng::ForStream(7, 0);
  double min_h = std::numeric_limits<double>::infinity();
  for (int start = 0; start < 3000; ++start) {
    Vec6 u;
    for (int j = 0; j < 6; ++j) u[j] = rng.Normal();
    u.normalize();
    double step = 0.05;
    for (int it = 0; it < 300; ++it) {
      size_t arg = 0;
      double h = -std::numeric_limits<double>::infinity();
      for (size_t i = 0; i < w.size(); ++i) {
        if (u.dot(w[i]) > h) {
          h = u.dot(w[i]);
          arg = i;
        }
      }
      min_h = std::min(min_h, h);
      u = (u - step * w[arg]).normalized();
      step *= 0.985;
    }
  }
  EXPECT_GE(min_h, r.epsilon - 1e-12);
  EXPECT_LT(min_h, r.epsilon + 5e-5);  // descent from 3000 directions comes within this of the facet
}

TEST_P(WrenchSpaceMethodTest, ConcurrentEvaluationMatchesSerial) {
  std::vector<std::vector<Contact>> sets;
  for (int i = 0; i < 40; ++i) {
    Rng rng = Rng::ForStream(5, i);
    sets.push_back(RandomContacts(rng, 8, Vec3::Zero(), 0.1));
  }
  std::vector<WrenchSpaceResult> serial(sets.size()), parallel(sets.size());
  WrenchSpaceWorkspace ws;
  for (size_t i = 0; i < sets.size(); ++i) serial[i] = EvaluateGraspWrenchSpace(sets[i], Vec3::Zero(), 0.1, Opt(), &ws);
  auto work = [&](size_t begin, bool own_workspace) {
    WrenchSpaceWorkspace local;
    for (size_t i = begin; i < sets.size(); i += 2)
      parallel[i] = EvaluateGraspWrenchSpace(sets[i], Vec3::Zero(), 0.1, Opt(), own_workspace ? &local : nullptr);
  };
  std::thread a(work, 0, true), b(work, 1, false);
  a.join();
  b.join();
  for (size_t i = 0; i < sets.size(); ++i) {
    EXPECT_EQ(parallel[i].force_closure, serial[i].force_closure);
    EXPECT_EQ(parallel[i].epsilon, serial[i].epsilon);
    EXPECT_EQ(parallel[i].volume, serial[i].volume);
    EXPECT_EQ(parallel[i].num_facets, serial[i].num_facets);
  }
}

INSTANTIATE_TEST_SUITE_P(WrenchSpace, WrenchSpaceMethodTest,
                         testing::Values(WrenchMethod::kExpandingPolytope, WrenchMethod::kQhull),
                         [](const testing::TestParamInfo<WrenchMethod>& param_info) {
                           return param_info.param == WrenchMethod::kQhull ? std::string("Qhull")
                                                                      : std::string("ExpandingPolytope");
                         });

}  // namespace
}  // namespace bigrasp
