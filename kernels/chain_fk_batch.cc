// ChainFkBatch: kernels/chain_fk.h's ChainFkFast on four configurations per call (the same joint
// steps, detail::ComposeInPlace / TranslateAlongZ / RotateAboutZ, on vectors). GCC vector
// extensions (four doubles per value): one AVX2 register where the CPU has AVX2, two SSE2
// registers otherwise. Each lane runs ChainFkFast's exact sequence of IEEE operations (no FMA: the
// clones target "avx2", which does not enable FMA contraction), so the poses are bit-identical to
// the scalar kernel's on every x86-64 CPU, and a reach map built from either is the same map.
#include <cstdint>
#include <cstring>

#include "kernels/chain_fk.h"

// The helpers pass V4 by value; all of them inline into the clones, so the note that a 32-byte
// vector argument has another ABI without AVX concerns no real call.
#pragma GCC diagnostic ignored "-Wpsabi"  // GCC and clang

namespace bigrasp::kernels {
namespace {

typedef double V4 __attribute__((vector_size(32)));
typedef int64_t I4 __attribute__((vector_size(32)));
static_assert(kFkLanes == 4, "V4 holds kFkLanes doubles");

inline V4 Splat(double x) { return V4{x, x, x, x}; }

// FastSinCos lane-wise: the same reduction, polynomials and quadrant selection.
inline void SinCos4(V4 v, V4* s, V4* c) {
  V4 r;
  I4 k_bits;
  detail::ReduceByQuarterTurns(v, &r, &k_bits);
  V4 sr, cp;
  detail::SinCosPolynomials(r, &sr, &cp);
  // Quadrant k & 3: odd swaps sin and cos; sin is negated in quadrants 2, 3, cos in 1, 2.
  const I4 swap = (k_bits & 1) != 0;
  const I4 neg_s = (k_bits & 2) != 0;
  const I4 neg_c = ((k_bits + 1) & 2) != 0;
  const V4 s0 = swap ? cp : sr;
  const V4 c0 = swap ? sr : cp;
  *s = neg_s ? -s0 : s0;
  *c = neg_c ? -c0 : c0;
}

#if defined(__GNUC__) && !defined(__clang__) && defined(__x86_64__) && !defined(BIGRASP_NO_CLONES)
#define BIGRASP_FK_CLONES __attribute__((target_clones("avx2", "default")))
#else
#define BIGRASP_FK_CLONES
#endif

BIGRASP_FK_CLONES void Batch(const FkChainFast& chain, const double* q, Pose* X_AB) {
  V4 R[9] = {Splat(1), Splat(0), Splat(0), Splat(0), Splat(1), Splat(0), Splat(0), Splat(0), Splat(1)};
  V4 p[3] = {Splat(0), Splat(0), Splat(0)};
  for (const FkChainFast::Joint& j : chain.joints) {
    detail::ComposeInPlace(R, p, j.R, j.p);
    V4 qv = Splat(0.0);
    if (j.var >= 0) {
      std::memcpy(&qv, q + j.var * kFkLanes, sizeof qv);
      qv = j.scale * qv;
    }
    const V4 v = qv + j.offset;
    if (j.prismatic) {
      detail::TranslateAlongZ(R, p, v);
    } else {
      V4 s, c;
      SinCos4(v, &s, &c);
      detail::RotateAboutZ(R, s, c);
    }
  }
  detail::ComposeInPlace(R, p, chain.R_last, chain.p_last);
  for (int lane = 0; lane < kFkLanes; ++lane) {
    auto& M = X_AB[lane].matrix();
    for (int r = 0; r < 3; ++r) {
      for (int c = 0; c < 3; ++c) M(r, c) = R[3 * r + c][lane];
      M(r, 3) = p[r][lane];
    }
    M(3, 0) = M(3, 1) = M(3, 2) = 0.0;
    M(3, 3) = 1.0;
  }
}

}  // namespace

void ChainFkBatch(const FkChainFast& chain, const double* q, Pose* X_AB) { Batch(chain, q, X_AB); }

}  // namespace bigrasp::kernels
