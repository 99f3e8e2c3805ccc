// The chain FK implementations against the reference, the tree FK RobotModel::ForwardKinematics
// (docs/kinematics.md, "FK implementations and grids: which is the reference"), on every profile
// chain of the three bundled / test robots (ARMAR-III, PR2 with its prismatic torso, YuMi):
//  - kernels::ChainFkFast (the reach map builder's axis-folded FK) directly against the tree FK,
//    not only against ChainForward (tests/reach/chain_fk_test.cc does that, on ARMAR-III only);
//  - kernels::ChainFkReference (the kernel's own plain reference) equals ChainForward exactly:
//    the same products in the same order on the same Chain::Element data.
#include <gtest/gtest.h>

#include "shared_data.h"

#include <cstring>
#include <string>
#include <vector>

#include "core/rng.h"
#include "kernels/chain_fk.h"
#include "kinematics/chain.h"
#include "kinematics/test_util.h"
#include "reach/reach_map.h"
#include "reach/robot_maps.h"

namespace bigrasp {
namespace {

// Chain FK vs composing the tree FK: products of the same ~20 rigid transforms, associated
// differently; round-off ~1e-15 per product (as chain_test.cc's kComposeTolerance).
constexpr double kTol = 1e-12;

double PoseDiff(const Pose& a, const Pose& b) { return (a.matrix() - b.matrix()).cwiseAbs().maxCoeff(); }

struct NamedChain {
  std::string name;
  Chain chain;
};

std::vector<NamedChain> ProfileChains(const RobotProfile& p) {
  return {{p.name() + " arms", p.ArmsChain()},
          {p.name() + " base", p.BaseChain()},
          {p.name() + " left arm", p.ArmChain(Side::kLeft)},
          {p.name() + " right arm", p.ArmChain(Side::kRight)}};
}

TEST(FkCrossCheck, ChainFkFastMatchesTreeFkOnEveryProfileChain) {
  BIGRASP_NEEDS_SHARED_DATA();
  for (const RobotProfile* p : {&testing::Armar3(), &testing::Pr2(), &testing::Yumi()}) {
    const RobotModel& model = p->model();
    std::vector<Pose> X_BK;
    for (const NamedChain& nc : ProfileChains(*p)) {
      SCOPED_TRACE(nc.name);
      const Chain& chain = nc.chain;
      const kernels::FkChainFast fast = kernels::CompileChainFk(ChainFkSpec(chain));
      const int from = model.LinkIndex(chain.from_link()), to = model.LinkIndex(chain.to_link());
      for (int s = 0; s < 100; ++s) {
        Rng rng = Rng::ForStream(41, s);
        VecX q_chain(chain.dof());
        for (int i = 0; i < chain.dof(); ++i) q_chain[i] = rng.Uniform(chain.lower()[i], chain.upper()[i]);
        // The profile's chains freeze mimic masters off the path at the open hands.
        VecX q = p->OpenHandsQ();
        chain.ToRobotQ(q_chain, &q);
        model.ForwardKinematics(q, &X_BK);
        const Pose X_BA = X_BK[from] * chain.X_FA(), X_BB = X_BK[to] * chain.X_TB();
        const Pose expected = X_BA.inverse() * X_BB;
        Pose X_fast;
        kernels::ChainFkFast(fast, q_chain.data(), &X_fast);
        EXPECT_LT(PoseDiff(X_fast, expected), kTol) << "sample " << s;
      }
    }
  }
}

TEST(FkCrossCheck, BatchedMapBuildEqualsThePlainBuildOnEveryProfileChain) {
  // The reach map build's fast path (FK four samples at a time, bucketed counting) against its
  // plain twin (per-sample FK, hash tables) on the real robots' chains (PR2, YuMi: mimic-coupled
  // grippers, prismatic torso) as well as ARMAR-III: bit-identical poses, the same cells.
  BIGRASP_NEEDS_SHARED_DATA();
  for (const RobotProfile* p : {&testing::Armar3(), &testing::Pr2(), &testing::Yumi()}) {
    for (const NamedChain& nc : ProfileChains(*p)) {
      SCOPED_TRACE(nc.name);
      const PoseSampler one = ChainPoseSampler(nc.chain)();
      const PoseBatchSampler batch = ChainPoseBatchSampler(nc.chain)();
      Rng rng_a = Rng::ForStream(43, 1), rng_b = Rng::ForStream(43, 1);
      Pose X[13];
      bool ok[13];
      batch(rng_a, 13, X, ok);
      for (int i = 0; i < 13; ++i) {
        Pose Y;
        ASSERT_TRUE(one(rng_b, &Y));
        ASSERT_TRUE(ok[i]);
        ASSERT_EQ(0, std::memcmp(X[i].data(), Y.data(), sizeof(double) * 16)) << "sample " << i;
      }
      const ReachGrid grid = ReachGridForChain(nc.chain, 0.1, 4);
      ReachBuildOptions opt;
      opt.samples = 3 * ReachMap::kBuildBlock + 5;
      opt.threads = 2;
      opt.hash_tables = true;
      const ReachMap plain = ReachMap::Build(grid, {}, ChainPoseSampler(nc.chain), opt);
      opt.hash_tables = false;
      const ReachMap fast = ReachMap::Build(grid, {}, ChainPoseBatchSampler(nc.chain), opt);
      // A fixed or one-joint base chain (YuMi, PR2's torso lift) reaches a cell or a few.
      EXPECT_GT(fast.num_cells(), nc.chain.dof() >= 6 ? 100u : 0u);
      EXPECT_EQ(fast.SortedCells(), plain.SortedCells());
    }
  }
}

TEST(FkCrossCheck, KernelReferenceEqualsChainForwardExactly) {
  BIGRASP_NEEDS_SHARED_DATA();
  for (const RobotProfile* p : {&testing::Armar3(), &testing::Pr2(), &testing::Yumi()}) {
    for (const NamedChain& nc : ProfileChains(*p)) {
      SCOPED_TRACE(nc.name);
      const Chain& chain = nc.chain;
      const kernels::FkChainSpec spec = ChainFkSpec(chain);
      ChainWorkspace ws(chain);
      for (int s = 0; s < 100; ++s) {
        Rng rng = Rng::ForStream(43, s);
        VecX q(chain.dof());
        for (int i = 0; i < chain.dof(); ++i) q[i] = rng.Uniform(chain.lower()[i], chain.upper()[i]);
        const Pose a = kernels::ChainFkReference(spec, q.data());
        const Pose b = ChainForward(chain, q, ws);
        EXPECT_TRUE((a.matrix().array() == b.matrix().array()).all())
            << "sample " << s << ": max difference " << PoseDiff(a, b);
      }
    }
  }
}

}  // namespace
}  // namespace bigrasp
