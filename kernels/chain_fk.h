// Fast forward kinematics of a serial chain for the reachability map builder (the inner loop of
// `bigrasp reach build`), plus the plain reference it is tested against
// (tests/reach/chain_fk_test.cc), and a batched twin (ChainFkBatch, chain_fk_batch.cc) that
// evaluates four configurations per call in SIMD lanes.
//
// A chain is a product X_AB = prod_i (X_fixed_i * Motion(axis_i, v_i)) * X_last_B with joint value
// v_i = scale_i * q[var_i] + offset_i (var_i < 0: v_i = offset_i), Motion a rotation about (revolute)
// or translation along (prismatic) the unit axis_i. This matches kinematics/chain.h's Chain.
//
// The fast version folds a rotation R_i with R_i * z = axis_i into the fixed transforms, so every
// joint becomes a rotation about (translation along) z: Rot(axis, v) = R_i Rz(v) R_i^T, and
// R_i^T is absorbed by the next fixed transform. Per joint that leaves one 3x4 product, one
// sin/cos pair and a 2-column update. No allocation.
#pragma once

#include <cmath>
#include <cstdint>
#include <cstring>
#include <vector>

#include "core/types.h"

namespace bigrasp::kernels {

/// One moving joint of a chain in the plain (unfolded) form.
struct FkJointSpec {
  Pose X_fixed = Pose::Identity();  ///< From the previous joint's moved frame (or A) to this joint.
  bool prismatic = false;           ///< false: revolute about axis, true: translation along it.
  Vec3 axis = Vec3::UnitZ();        ///< Unit axis in the frame after X_fixed.
  int var = -1;                     ///< Index into q; -1 = frozen at `offset`.
  double scale = 1.0;
  double offset = 0.0;
};

struct FkChainSpec {
  std::vector<FkJointSpec> joints;
  Pose X_last_B = Pose::Identity();
};

/// Reference: the obvious product with Eigen's AngleAxis. q needs at least max(var) + 1 entries.
inline Pose ChainFkReference(const FkChainSpec& spec, const double* q) {
  Pose X = Pose::Identity();
  for (const FkJointSpec& j : spec.joints) {
    const double v = (j.var >= 0 ? j.scale * q[j.var] : 0.0) + j.offset;
    X = X * j.X_fixed;
    if (j.prismatic) {
      X.translate(v * j.axis);
    } else {
      X.rotate(Eigen::AngleAxisd(v, j.axis));
    }
  }
  return X * spec.X_last_B;
}

/// The compiled (axis-folded) chain for ChainFkFast.
struct FkChainFast {
  struct Joint {
    double R[9];  ///< Row-major rotation of the folded fixed transform.
    double p[3];
    bool prismatic;
    int var;
    double scale, offset;
  };
  std::vector<Joint> joints;
  double R_last[9], p_last[3];
};

namespace detail {
// FastSinCos's argument reduction: k = nearbyint(v * 2/pi), r = v - k pi/2 in two parts (Cody-Waite).
constexpr double kTwoOverPi = 0.63661977236758134308;
constexpr double kPiOver2Hi = 1.57079632673412561417;      // first 33 bits of pi/2
constexpr double kPiOver2Lo = 6.07710050650619224932e-11;  // pi/2 - kPiOver2Hi
// Adding 1.5 * 2^52 rounds to an integer (round to nearest even, exact for |x| < 2^51), and the
// sum's low mantissa bits hold that integer mod 4: nearbyint without the libm call.
constexpr double kRoundToInteger = 6755399441055744.0;

/// v = k pi/2 + r with |r| <= pi/4: writes r and the bits of k + 1.5 * 2^52 (k mod 4 = k_bits & 3).
/// Bits is uint64_t for T = double, the matching integer vector for SIMD lanes.
template <typename T, typename Bits>
inline void ReduceByQuarterTurns(const T& v, T* r, Bits* k_bits) {
  const T kr = v * kTwoOverPi + kRoundToInteger;
  const T k = kr - kRoundToInteger;
  static_assert(sizeof(Bits) == sizeof(T), "k_bits holds the bits of kr");
  std::memcpy(k_bits, &kr, sizeof kr);
  *r = (v - k * kPiOver2Hi) - k * kPiOver2Lo;
}

/// sin r and cos r on [-pi/4, pi/4] (Taylor polynomials to degree 17/18), for T = double and for
/// the SIMD lanes of ChainFkBatch: one definition, so both evaluate the same operations.
template <typename T>
inline void SinCosPolynomials(const T& r, T* sin_r, T* cos_r) {
  const T r2 = r * r;
  // sin r = r (1 - r2/3! + r2^2/5! - ...), cos r = 1 - r2/2! + ...
  const T sp = 1.0 + r2 * (-1.0 / 6 + r2 * (1.0 / 120 + r2 * (-1.0 / 5040 + r2 * (1.0 / 362880 +
               r2 * (-1.0 / 39916800 + r2 * (1.0 / 6227020800 + r2 * (-1.0 / 1307674368000 +
               r2 * (1.0 / 355687428096000.0))))))));
  *cos_r = 1.0 + r2 * (-0.5 + r2 * (1.0 / 24 + r2 * (-1.0 / 720 + r2 * (1.0 / 40320 +
           r2 * (-1.0 / 3628800 + r2 * (1.0 / 479001600 + r2 * (-1.0 / 87178291200.0 +
           r2 * (1.0 / 20922789888000.0 + r2 * (-1.0 / 6402373705728000.0)))))))));
  *sin_r = r * sp;
}
}  // namespace detail

/// sin and cos of v together, accurate to a few ulp for |v| < 1e5 (Cody-Waite reduction by pi/2,
/// Taylor polynomials to degree 17/18 on [-pi/4, pi/4]); inlinable, unlike libm's sincos.
inline void FastSinCos(double v, double* s, double* c) {
  double r;
  uint64_t k_bits;
  detail::ReduceByQuarterTurns(v, &r, &k_bits);
  double sr, cp;
  detail::SinCosPolynomials(r, &sr, &cp);
  switch (k_bits & 3) {
    case 0: *s = sr; *c = cp; break;
    case 1: *s = cp; *c = -sr; break;
    case 2: *s = -sr; *c = -cp; break;
    default: *s = -cp; *c = sr; break;
  }
}

namespace detail {
/// A rotation taking z onto the unit vector a.
inline Mat3 RotationZTo(const Vec3& a) {
  return Quat::FromTwoVectors(Vec3::UnitZ(), a).toRotationMatrix();
}
inline void StoreRowMajor(const Pose& X, double* R, double* p) {
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) R[3 * r + c] = X.linear()(r, c);
    p[r] = X.translation()[r];
  }
}
// One joint's steps, templates for T = double (ChainFkFast) and for the SIMD lanes of
// ChainFkBatch: one definition, so both evaluate the same operations in the same order.
/// (R, p) <- (R, p) * (Rf, pf); R, Rf row-major 3x3.
template <typename T>
inline void ComposeInPlace(T* R, T* p, const double* Rf, const double* pf) {
  T Rn[9];
  for (int r = 0; r < 3; ++r) {
    const T a0 = R[3 * r], a1 = R[3 * r + 1], a2 = R[3 * r + 2];
    p[r] += a0 * pf[0] + a1 * pf[1] + a2 * pf[2];
    Rn[3 * r] = a0 * Rf[0] + a1 * Rf[3] + a2 * Rf[6];
    Rn[3 * r + 1] = a0 * Rf[1] + a1 * Rf[4] + a2 * Rf[7];
    Rn[3 * r + 2] = a0 * Rf[2] + a1 * Rf[5] + a2 * Rf[8];
  }
  for (int i = 0; i < 9; ++i) R[i] = Rn[i];
}
/// p <- p + v R z (a prismatic joint along the folded z axis).
template <typename T>
inline void TranslateAlongZ(const T* R, T* p, const T& v) {
  p[0] += v * R[2];
  p[1] += v * R[5];
  p[2] += v * R[8];
}
/// R <- R Rz(v) given s = sin v, c = cos v (a revolute joint about the folded z axis).
template <typename T>
inline void RotateAboutZ(T* R, const T& s, const T& c) {
  for (int r = 0; r < 3; ++r) {
    const T x = R[3 * r], y = R[3 * r + 1];
    R[3 * r] = c * x + s * y;
    R[3 * r + 1] = -s * x + c * y;
  }
}
}  // namespace detail

/// Compiles a chain spec for ChainFkFast (axes must be non-zero; they are normalised).
inline FkChainFast CompileChainFk(const FkChainSpec& spec) {
  FkChainFast fast;
  Mat3 R_prev_align = Mat3::Identity();  // R_{i-1}: absorbed (transposed) into the next fixed part
  for (const FkJointSpec& j : spec.joints) {
    const Mat3 R_align = detail::RotationZTo(j.axis.normalized());
    Pose F = Pose::Identity();
    F.linear() = R_prev_align.transpose() * j.X_fixed.linear() * R_align;
    F.translation() = R_prev_align.transpose() * j.X_fixed.translation();
    FkChainFast::Joint fj;
    detail::StoreRowMajor(F, fj.R, fj.p);
    fj.prismatic = j.prismatic;
    fj.var = j.var;
    fj.scale = j.scale;
    fj.offset = j.offset;
    fast.joints.push_back(fj);
    R_prev_align = R_align;
  }
  Pose last = Pose::Identity();
  last.linear() = R_prev_align.transpose() * spec.X_last_B.linear();
  last.translation() = R_prev_align.transpose() * spec.X_last_B.translation();
  detail::StoreRowMajor(last, fast.R_last, fast.p_last);
  return fast;
}

/// Fast FK: writes X_AB. Allocation-free.
inline void ChainFkFast(const FkChainFast& chain, const double* q, Pose* X_AB) {
  double R[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1};
  double p[3] = {0, 0, 0};
  for (const FkChainFast::Joint& j : chain.joints) {
    detail::ComposeInPlace(R, p, j.R, j.p);
    const double v = (j.var >= 0 ? j.scale * q[j.var] : 0.0) + j.offset;
    if (j.prismatic) {
      detail::TranslateAlongZ(R, p, v);
    } else {
      double s, c;
      FastSinCos(v, &s, &c);
      detail::RotateAboutZ(R, s, c);
    }
  }
  detail::ComposeInPlace(R, p, chain.R_last, chain.p_last);
  auto& M = X_AB->matrix();
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) M(r, c) = R[3 * r + c];
    M(r, 3) = p[r];
  }
  M.row(3) << 0.0, 0.0, 0.0, 1.0;
}

/// Lanes of ChainFkBatch.
constexpr int kFkLanes = 4;

/// ChainFkFast on kFkLanes configurations at once, lane-wise the same operations in the same order
/// (no fused multiply-add), so each pose is bit-identical to ChainFkFast's (tests/reach/
/// chain_fk_test.cc checks it). q is lane-major: q[var * kFkLanes + lane]. Writes X_AB[0..kFkLanes).
/// Built for AVX2 and plain x86-64 (the CPU picks at load time; both give the same bits).
void ChainFkBatch(const FkChainFast& chain, const double* q, Pose* X_AB);

}  // namespace bigrasp::kernels
