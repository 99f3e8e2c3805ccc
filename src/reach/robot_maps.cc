#include "reach/robot_maps.h"

#include <algorithm>

#include "core/error.h"
#include "core/hash.h"
#include "core/version.h"
#include "kernels/chain_fk.h"

namespace bigrasp {

const char* ReachChainName(ReachChainKind kind) { return kind == ReachChainKind::kArms ? "arms" : "base"; }

ReachChainKind ParseReachChain(const std::string& name) {
  if (name == "arms") return ReachChainKind::kArms;
  if (name == "base") return ReachChainKind::kBase;
  Fail("reach: unknown chain '", name, "'; expected arms or base");
}

std::string RobotReachHash(const RobotProfile& profile) {
  return Sha256Hex("profile:" + profile.profile_sha256() + " urdf:" + profile.urdf_sha256());
}

Chain ReachChain(const RobotProfile& profile, ReachChainKind kind) {
  return kind == ReachChainKind::kArms ? profile.ArmsChain() : profile.BaseChain();
}

ReachDefaults DefaultReachSettings(ReachChainKind kind) {
  if (kind == ReachChainKind::kArms) return {0.05, 8, 32000000};
  return {0.025, 12, 10000000};
}

kernels::FkChainSpec ChainFkSpec(const Chain& chain) {
  kernels::FkChainSpec spec;
  for (const Chain::Element& e : chain.elements()) {
    kernels::FkJointSpec j;
    j.X_fixed = e.X_fixed;
    j.prismatic = e.type == JointType::kPrismatic;
    BIGRASP_CHECK(e.type != JointType::kFixed, "chain element with a fixed joint");
    j.axis = e.axis;
    j.var = e.var;
    j.scale = e.scale;
    j.offset = e.offset;
    spec.joints.push_back(j);
  }
  spec.X_last_B = chain.X_last_B();
  return spec;
}

PoseSamplerFactory ChainPoseSampler(const Chain& chain, ChainConfigFilter filter) {
  auto fk = std::make_shared<const kernels::FkChainFast>(kernels::CompileChainFk(ChainFkSpec(chain)));
  const VecX lower = chain.lower(), range = chain.upper() - chain.lower();
  return [fk, lower, range, filter]() -> PoseSampler {
    auto q = std::make_shared<VecX>(lower.size());
    return [fk, lower, range, filter, q](Rng& rng, Pose* X_AB) {
      VecX& qq = *q;
      for (Eigen::Index i = 0; i < qq.size(); ++i) qq[i] = lower[i] + range[i] * rng.Uniform();
      if (filter && !filter(qq)) return false;
      kernels::ChainFkFast(*fk, qq.data(), X_AB);
      return true;
    };
  };
}

PoseBatchSamplerFactory ChainPoseBatchSampler(const Chain& chain, ChainConfigFilter filter) {
  auto fk = std::make_shared<const kernels::FkChainFast>(kernels::CompileChainFk(ChainFkSpec(chain)));
  const VecX lower = chain.lower(), range = chain.upper() - chain.lower();
  return [fk, lower, range, filter]() -> PoseBatchSampler {
    struct Scratch {
      VecX q;
      std::vector<double> lanes;  // q[var * kFkLanes + lane] of one group of kFkLanes samples
    };
    auto scratch = std::make_shared<Scratch>();
    scratch->q.resize(lower.size());
    scratch->lanes.assign(std::max<Eigen::Index>(lower.size(), 1) * kernels::kFkLanes, 0.0);
    return [fk, lower, range, filter, scratch](Rng& rng, int n, Pose* X_AB, bool* ok) {
      VecX& q = scratch->q;
      double* lanes = scratch->lanes.data();
      const Eigen::Index dof = q.size();
      for (int first = 0; first < n; first += kernels::kFkLanes) {
        const int m = std::min(kernels::kFkLanes, n - first);
        for (int lane = 0; lane < m; ++lane) {
          for (Eigen::Index i = 0; i < dof; ++i) q[i] = lower[i] + range[i] * rng.Uniform();
          ok[first + lane] = !filter || filter(q);
          for (Eigen::Index i = 0; i < dof; ++i) lanes[i * kernels::kFkLanes + lane] = q[i];
        }
        if (m == kernels::kFkLanes) {
          kernels::ChainFkBatch(*fk, lanes, X_AB + first);
        } else {
          for (int lane = 0; lane < m; ++lane) {
            for (Eigen::Index i = 0; i < dof; ++i) q[i] = lanes[i * kernels::kFkLanes + lane];
            kernels::ChainFkFast(*fk, q.data(), X_AB + first + lane);
          }
        }
      }
    };
  };
}

ReachGrid ReachGridForChain(const Chain& chain, double cell_size, int orientation_divisions) {
  constexpr int kBoundSamples = 200000;
  constexpr uint64_t kBoundSeed = 0xB0B0;
  const PoseSampler sample = ChainPoseSampler(chain)();
  Rng rng(kBoundSeed);
  Vec3 lo = Vec3::Constant(1e300), hi = Vec3::Constant(-1e300);
  Pose X = Pose::Identity();
  for (int i = 0; i < kBoundSamples; ++i) {
    sample(rng, &X);
    lo = lo.cwiseMin(X.translation());
    hi = hi.cwiseMax(X.translation());
  }
  const Vec3 margin = 0.05 * (hi - lo) + Vec3::Constant(cell_size);
  ReachGrid g;
  // Snap the box to whole cells of a grid through the origin (nicer slices, stable across runs).
  for (int k = 0; k < 3; ++k) {
    g.lower[k] = std::floor((lo[k] - margin[k]) / cell_size) * cell_size;
    g.upper[k] = std::ceil((hi[k] + margin[k]) / cell_size) * cell_size;
  }
  g.cell_size = cell_size;
  g.orientation_divisions = orientation_divisions;
  return g;
}

ReachMap BuildRobotReachMap(const RobotProfile& profile, ReachChainKind kind,
                            const RobotReachOptions& options) {
  const Chain chain = ReachChain(profile, kind);
  if (chain.dof() == 0) Fail("reach build: the ", ReachChainName(kind), " chain of '", profile.name(), "' has no joints");
  const ReachDefaults d = DefaultReachSettings(kind);
  const double cell = options.cell_size > 0 ? options.cell_size : d.cell_size;
  const int divisions = options.orientation_divisions > 0 ? options.orientation_divisions : d.orientation_divisions;
  const ReachGrid grid = ReachGridForChain(chain, cell, divisions);
  ReachMapInfo info;
  info.robot = profile.name();
  info.profile_sha256 = RobotReachHash(profile);
  info.chain = ReachChainName(kind);
  info.frame_a = kind == ReachChainKind::kArms ? "L" : "B";
  info.frame_b = kind == ReachChainKind::kArms ? "R" : "C";
  info.software = "bigrasp " + Version() + " (" + GitSha() + ")";
  return ReachMap::Build(grid, info, ChainPoseBatchSampler(chain, options.filter), options.build);
}

ReachMap LoadRobotReachMap(const std::string& path, const RobotProfile& profile, ReachChainKind kind) {
  return ReachMap::Load(path, RobotReachHash(profile), ReachChainName(kind));
}

}  // namespace bigrasp
