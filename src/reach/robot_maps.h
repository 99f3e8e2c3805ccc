// Robot wiring of the reachability maps: the two maps per robot of the paper (Sec. II-A) built
// from a RobotProfile's chains with the fast FK kernel (kernels/chain_fk.h).
//
//  - arms: A = L (left grasp frame), B = R (right grasp frame), the chain L -> left arm backwards ->
//    Center of Arms -> right arm -> R (RobotProfile::ArmsChain()). Value: "where can the right
//    hand be, given the left hand" (X_LR).
//  - base: A = B (robot base link), B = C (Center of Arms), over the platform yaw and hip joints
//    (RobotProfile::BaseChain()). The platform's planar translation is not a joint here: it is
//    free, and ReachMap::CountFreeXY handles it at query time.
#pragma once

#include <functional>
#include <string>

#include "kernels/chain_fk.h"
#include "kinematics/chain.h"
#include "kinematics/robot_profile.h"
#include "reach/reach_map.h"

namespace bigrasp {

enum class ReachChainKind { kArms, kBase };
/// "arms" / "base".
const char* ReachChainName(ReachChainKind kind);
/// Parses "arms" / "base"; throws Error "reach: unknown chain 'x'; expected arms or base".
ReachChainKind ParseReachChain(const std::string& name);

/// The robot identity stored in a map's header (ReachMapInfo::profile_sha256): SHA-256 over the
/// profile file's and the URDF file's SHA-256, so editing either invalidates the maps.
std::string RobotReachHash(const RobotProfile& profile);

/// The chain a map of `kind` covers (arms: X_LR, base: X_BC).
Chain ReachChain(const RobotProfile& profile, ReachChainKind kind);

/// Default resolution per chain, chosen from the accuracy table in docs/bench/reach.md.
struct ReachDefaults {
  double cell_size;           ///< m
  int orientation_divisions;  ///< SO3Grid n
  uint64_t samples;
};
ReachDefaults DefaultReachSettings(ReachChainKind kind);

/// Grid bounds for a chain: the bounding box of the tip positions of 200000 seeded random
/// configurations, grown by 5% of its size plus one cell on every side (so samples outside the
/// box are rare; the build counts them in ReachMapInfo::out_of_bounds). Deterministic.
ReachGrid ReachGridForChain(const Chain& chain, double cell_size, int orientation_divisions);

/// Accepts or rejects a chain configuration (size chain.dof()), e.g. "not self-colliding".
/// Called concurrently from the worker threads: must be thread-safe.
using ChainConfigFilter = std::function<bool(const VecX& q_chain)>;

/// A pose sampler for a chain: q uniform within the chain's limits (one Rng draw per DoF, in
/// chain variable order), X_AB by the fast FK kernel; rejects q for which `filter` (if set)
/// returns false.
PoseSamplerFactory ChainPoseSampler(const Chain& chain, ChainConfigFilter filter = nullptr);
/// The same samples, batched: q drawn per sample in the same order, the FK four configurations at a
/// time (kernels::ChainFkBatch, bit-identical poses), so a map built from it equals one built
/// from ChainPoseSampler. What BuildRobotReachMap uses.
PoseBatchSamplerFactory ChainPoseBatchSampler(const Chain& chain, ChainConfigFilter filter = nullptr);
/// The fast FK kernel's description of `chain` (kernels/chain_fk.h), as the samplers compile it.
kernels::FkChainSpec ChainFkSpec(const Chain& chain);

struct RobotReachOptions {
  ReachBuildOptions build;       ///< samples, seed, threads, progress.
  double cell_size = 0.0;        ///< m; 0 = DefaultReachSettings(kind).cell_size.
  int orientation_divisions = 0; ///< 0 = DefaultReachSettings(kind).orientation_divisions.
  ChainConfigFilter filter;      ///< Optional rejection hook (self-collision once available).
};

/// Builds the `kind` map of a robot. The map's info names the robot, the robot hash
/// (RobotReachHash), the chain and its frames.
ReachMap BuildRobotReachMap(const RobotProfile& profile, ReachChainKind kind,
                            const RobotReachOptions& options);

/// Loads a map and checks that it was built for this profile and chain (Error otherwise).
ReachMap LoadRobotReachMap(const std::string& path, const RobotProfile& profile, ReachChainKind kind);

}  // namespace bigrasp
