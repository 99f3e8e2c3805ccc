// The fast FK kernel (kernels/chain_fk.h) against its plain reference and against the kinematics
// layer's ChainForward on the bundled robot's chains.
#include "kernels/chain_fk.h"

#include <gtest/gtest.h>

#include <cstring>
#include <memory>

#include "core/rng.h"
#include "kinematics/chain.h"
#include "kinematics/ik.h"
#include "kinematics/robot_profile.h"
#include "reach/robot_maps.h"

namespace bigrasp {
namespace {

// Both are products of ~20 rigid transforms in double precision.
constexpr double kTol = 1e-12;

double PoseDiff(const Pose& a, const Pose& b) { return (a.matrix() - b.matrix()).cwiseAbs().maxCoeff(); }

TEST(ChainFk, FastSinCosMatchesLibm) {
  Rng rng(2);
  double worst = 0.0;
  for (int i = 0; i < 200000; ++i) {
    const double v = i < 1000 ? (i - 500) * M_PI / 4 : rng.Uniform(-40.0, 40.0);
    double s, c;
    kernels::FastSinCos(v, &s, &c);
    worst = std::max({worst, std::abs(s - std::sin(v)), std::abs(c - std::cos(v))});
  }
  EXPECT_LT(worst, 1e-15);
}

TEST(ChainFk, FastMatchesReferenceOnRandomChains) {
  Rng rng(21);
  for (int trial = 0; trial < 50; ++trial) {
    kernels::FkChainSpec spec;
    const int n = 1 + static_cast<int>(rng.UniformInt(10));
    for (int i = 0; i < n; ++i) {
      kernels::FkJointSpec j;
      j.X_fixed = Pose::Identity();
      j.X_fixed.rotate(rng.UniformRotation());
      j.X_fixed.translation() = Vec3(rng.Uniform(-0.3, 0.3), rng.Uniform(-0.3, 0.3), rng.Uniform(-0.3, 0.3));
      j.prismatic = rng.Uniform() < 0.2;
      // Include axes along +-z (the degenerate cases of the folding rotation).
      const double pick = rng.Uniform();
      j.axis = pick < 0.1 ? Vec3::UnitZ() : pick < 0.2 ? Vec3(-Vec3::UnitZ()) : rng.UnitVector();
      j.var = rng.Uniform() < 0.1 ? -1 : i;
      j.scale = rng.Uniform() < 0.3 ? -1.0 : 1.0;
      j.offset = rng.Uniform(-0.5, 0.5);
      spec.joints.push_back(j);
    }
    spec.X_last_B.rotate(rng.UniformRotation());
    spec.X_last_B.translation() = Vec3(0.1, 0.0, -0.2);
    const kernels::FkChainFast fast = kernels::CompileChainFk(spec);
    for (int k = 0; k < 20; ++k) {
      double q[10];
      for (double& v : q) v = rng.Uniform(-3, 3);
      Pose X_fast;
      kernels::ChainFkFast(fast, q, &X_fast);
      EXPECT_LT(PoseDiff(X_fast, kernels::ChainFkReference(spec, q)), kTol) << "trial " << trial;
    }
  }
}

TEST(ChainFk, BatchIsBitIdenticalToFastOnRandomChains) {
  // Lane-wise the same IEEE operations: equal bits, not only close, so maps built either way are
  // the same map. Includes frozen and prismatic joints, large and negative angles (every quadrant
  // of the sin/cos reduction) and +-z axes.
  Rng rng(33);
  for (int trial = 0; trial < 60; ++trial) {
    kernels::FkChainSpec spec;
    const int n = 1 + static_cast<int>(rng.UniformInt(16));
    for (int i = 0; i < n; ++i) {
      kernels::FkJointSpec j;
      j.X_fixed.rotate(rng.UniformRotation());
      j.X_fixed.translation() = Vec3(rng.Uniform(-0.3, 0.3), rng.Uniform(-0.3, 0.3), rng.Uniform(-0.3, 0.3));
      j.prismatic = rng.Uniform() < 0.2;
      j.axis = rng.Uniform() < 0.2 ? Vec3::UnitZ() : rng.UnitVector();
      j.var = rng.Uniform() < 0.1 ? -1 : i;
      j.scale = rng.Uniform() < 0.3 ? -1.0 : 1.0;
      j.offset = rng.Uniform(-0.5, 0.5);
      spec.joints.push_back(j);
    }
    const kernels::FkChainFast fast = kernels::CompileChainFk(spec);
    for (int k = 0; k < 20; ++k) {
      double lanes[16 * kernels::kFkLanes];
      for (double& v : lanes) v = rng.Uniform() < 0.1 ? rng.Uniform(-1e4, 1e4) : rng.Uniform(-7, 7);
      Pose batch[kernels::kFkLanes];
      kernels::ChainFkBatch(fast, lanes, batch);
      for (int lane = 0; lane < kernels::kFkLanes; ++lane) {
        double q[16];
        for (int i = 0; i < 16; ++i) q[i] = lanes[i * kernels::kFkLanes + lane];
        Pose one;
        kernels::ChainFkFast(fast, q, &one);
        ASSERT_EQ(0, std::memcmp(batch[lane].data(), one.data(), sizeof(double) * 16))
            << "trial " << trial << " lane " << lane << "\n" << batch[lane].matrix() << "\n" << one.matrix();
      }
    }
  }
}

TEST(ChainFk, BatchSamplerDrawsTheSamplesOfTheSampler) {
  // Same random draws, same filter decisions, bit-identical poses, for batch sizes that are not a
  // multiple of the lane count (the scalar tail).
  const RobotProfile profile = RobotProfile::Load(std::string(BIGRASP_SOURCE_DIR) + "/data/robots/armar3/armar3.json");
  const Chain chain = ReachChain(profile, ReachChainKind::kArms);
  const ChainConfigFilter filter = [](const VecX& q) { return q[0] + q[3] < 0.2; };
  const PoseSampler one = ChainPoseSampler(chain, filter)();
  const PoseBatchSampler batch = ChainPoseBatchSampler(chain, filter)();
  for (const int n : {1, 3, 4, 7, 64}) {
    Rng rng_a = Rng::ForStream(8, n), rng_b = Rng::ForStream(8, n);
    std::vector<Pose> X(n);
    std::unique_ptr<bool[]> ok(new bool[n]);
    batch(rng_a, n, X.data(), ok.get());
    int rejected = 0;
    for (int i = 0; i < n; ++i) {
      Pose Y = Pose::Identity();
      const bool ok_one = one(rng_b, &Y);
      ASSERT_EQ(ok[i], ok_one) << i;
      rejected += !ok_one;
      if (ok_one) {
        ASSERT_EQ(0, std::memcmp(X[i].data(), Y.data(), sizeof(double) * 16)) << i;
      }
    }
    EXPECT_EQ(rng_a.NextU64(), rng_b.NextU64());
    if (n == 64) {
      EXPECT_GT(rejected, 0);
    }
  }
}

TEST(ChainFk, SamplerMatchesChainForwardOnArmar3) {
  const RobotProfile profile = RobotProfile::Load(std::string(BIGRASP_SOURCE_DIR) + "/data/robots/armar3/armar3.json");
  for (ReachChainKind kind : {ReachChainKind::kArms, ReachChainKind::kBase}) {
    const Chain chain = ReachChain(profile, kind);
    ChainWorkspace ws(chain);
    const PoseSampler sampler = ChainPoseSampler(chain)();
    for (int i = 0; i < 200; ++i) {
      // The sampler draws q in chain order from the rng: replay the same draws.
      Rng rng_a = Rng::ForStream(3, i), rng_b = Rng::ForStream(3, i);
      Pose X_fast;
      ASSERT_TRUE(sampler(rng_a, &X_fast));
      VecX q(chain.dof());
      for (int k = 0; k < chain.dof(); ++k) q[k] = chain.lower()[k] + (chain.upper()[k] - chain.lower()[k]) * rng_b.Uniform();
      EXPECT_LT(PoseDiff(X_fast, ChainForward(chain, q, ws)), kTol) << ReachChainName(kind);
    }
  }
}

}  // namespace
}  // namespace bigrasp
