// SO3Grid: a near-uniform discretisation of the rotation group, used as the orientation part of the
// 6D reachability maps.
//
// Choice: the "cubed hypersphere" on unit quaternions with arctan (equal-angle) warping
// (Yershova & LaValle's cubed-sphere construction lifted to S^3). A rotation's quaternion q and -q
// are the same rotation, so only 4 of the 8 cube faces of the 4D hypercube are needed: the face m
// is the component with the largest magnitude (made positive by flipping the sign of q), and the
// other three components divided by q_m are mapped through u = atan(t) / (pi/4) into [-1, 1] and
// binned into n equal intervals each. Cells: 4 * n^3.
//
// Why not Euler-angle bins: their cell volumes vary with cos(pitch) (cells at the poles are
// vanishingly small) and neighbouring cells have very different sizes. The cubed hypersphere gives
// O(1) cell lookups with no trigonometric search, cells with simple integer neighbours inside a
// face, and a max/min cell volume ratio that is at most 9/4 for every n (the range of the warped
// density on a face; derived and checked in tests/reach/so3_grid_test.cc, docs/reach.md): exactly
// 1.615 at n = 4, vs. 4.713 for the unwarped gnomonic cube (whose bound is 16). Yershova's
// Hopf-fibration grid is more uniform still but its lookup is more involved; the simple cube is
// enough for a count map.
//
// Resolution: along a face's axis one bin spans a rotation angle of about pi / n (180 deg / n), so
// n = 8 gives ~22.5 deg cells, n = 12 gives ~15 deg.
#pragma once

#include <cstdint>
#include <vector>

#include "core/types.h"

namespace bigrasp {

class So3Grid {
 public:
  /// `divisions` n >= 1 bins per face axis; 4 * n^3 cells. Throws Error if n < 1 or n > 256.
  explicit So3Grid(int divisions);

  int divisions() const { return n_; }
  int num_cells() const { return 4 * n_ * n_ * n_; }
  /// Nominal angular size of one bin (rad): the rotation angle spanned by one bin along a face
  /// axis near the face centre, pi / n.
  double bin_angle() const { return M_PI / n_; }

  /// The cell of a rotation given as a quaternion (need not be normalised; q and -q give the same
  /// cell). Returns a value in [0, num_cells()).
  int CellOf(const Quat& q) const;
  /// The cell of a rotation matrix (must be orthonormal).
  int CellOf(const Mat3& R) const { return CellOf(Quat(R)); }
  /// The rotation at the centre of a cell (unit quaternion, CellOf(CellCenter(c)) == c).
  /// Precondition: 0 <= cell < num_cells().
  Quat CellCenter(int cell) const;

 private:
  int Bin(double t) const;  // bin of a face coordinate t = q_i / q_m in [-1, 1]
  int n_;
  std::vector<double> upper_t_;  // upper_t_[b]: t at the upper edge of bin b (tan-warped)
};

}  // namespace bigrasp
