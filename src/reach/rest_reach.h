// RestReachMap: the base map (chain B -> C, robot base to Center of Arms) projected onto what stays
// fixed when the robot may stand anywhere on the floor in front of a table: `plan --rest`'s test
// "does the robot pose chain reach this grasp's Center of Arms with the object resting on the
// table?" (docs/planner.md, "Resting poses").
//
// Frames: B robot base (z up), S the support frame of a resting pose (z up, the table plane is
// z = 0), C Center of Arms. The object rests on a table at height h in B; the platform may translate
// in x, y and turn about z, so the Center of Arms must be at
//   X_BC = Translation(x, y, h) * RotZ(yaw) * X_SC   for some x, y, yaw and h in [h_min, h_max].
// Two quantities do not change under x, y and yaw: the height z_BC = h + z_SC, and the up direction
// seen from C, u_C = R_BC^T e_z = R_SC^T e_z (RotZ leaves e_z alone). u_C is the full invariant of
// the orientation: R_BC and R'_BC have the same u_C exactly when R'_BC = RotZ(a) R_BC for some a.
// So X_SC is reachable iff some (x, y, yaw) puts X_BC in a reached map cell with z cell iz in the
// height range, i.e. iff the (z, u_C) "projected" set contains (iz, u_C).
//
// Construction (deterministic, once per run): the map's cells give per orientation cell o the z
// cells iz with a reached (ix, iy, iz, o) (count >= min_count; x, y are free, so any ix, iy will
// do). The unit sphere of u_C is a cube map of 6 * n^2 cells (equal-angle warp, as So3Grid). For a
// direction u the set Z(u) of reached z cells is the union over `yaw_steps` yaws a of the z cells of
// orientation cell CellOf(RotZ(a) * R_u), R_u any rotation with R_u^T e_z = u (the fibre of u). A
// sphere cell keeps the z cells in Z of its centre AND of its 4 corners (an erosion: a cell at the
// edge of the reached region is dropped rather than kept, so an accepted u_C is very likely reached
// itself). Lookup: the sphere cell of u_C, then any kept z cell overlapping [h_min, h_max] + z_SC.
// Exact in z (cells) and in x, y; approximate in u_C by the sphere cell (about 90 / n deg) and the
// yaw step (360 / yaw_steps deg); see docs/planner.md for the measured agreement with a brute force.
#pragma once

#include <cstdint>
#include <vector>

#include "core/types.h"
#include "reach/reach_map.h"

namespace bigrasp {

struct RestReachOptions {
  int sphere_divisions = 32;  ///< n: the u_C sphere has 6 n^2 cells (~2.8 deg at n = 32), 1..256.
  int yaw_steps = 360;        ///< yaws sampled along each fibre, >= 1.
  uint32_t min_count = 1;     ///< a map cell counts as reached with at least this many samples.
};

class RestReachMap {
 public:
  /// Projects `base_map` (a map over X_BC, frames B -> C). Throws Error for bad options.
  RestReachMap(const ReachMap& base_map, const RestReachOptions& options = {});

  /// Is there a height h in [h_min, h_max] (and any x, y, yaw) at which the base map reaches
  /// X_BC = Translation(x, y, h) * RotZ(yaw) * X_SC (see the file comment)? Thread-safe.
  bool Reachable(const Pose& X_SC, double h_min, double h_max) const;

  /// The sphere cell of a unit direction (in [0, 6 n^2)); exposed for tests.
  int SphereCell(const Vec3& u) const;
  /// Sphere cells with at least one kept z cell.
  int reached_sphere_cells() const;
  int num_sphere_cells() const { return 6 * n_ * n_; }
  const RestReachOptions& options() const { return options_; }

 private:
  Vec3 SphereDirection(int face, double a, double b) const;  // face coordinates in [-1, 1]
  RestReachOptions options_;
  int n_ = 0;
  int nz_ = 0, words_ = 0;
  double z0_ = 0, cell_ = 0;
  std::vector<uint64_t> mask_;  // (sphere cell) * words_ + word: bit iz = z cell kept
};

}  // namespace bigrasp
