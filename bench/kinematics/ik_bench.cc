// IK harness: for each chain, N random reachable targets (FK of uniform random joints within the
// limits), one SolveIk per target starting at mid-range, single thread. Prints a markdown table
// with success rate and median / mean / p95 time per solve and mean iterations.
//
// Usage: bench_ik [N=2000] [profile=data/robots/armar3/armar3.json]
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "core/pose.h"
#include "kinematics/ik.h"
#include "kinematics/robot_profile.h"

using namespace bigrasp;

namespace {

void Run(const char* label, const Chain& chain, int n, uint64_t seed, const IkOptions& opt) {
  ChainWorkspace ws(chain);
  std::vector<Pose> targets;
  Rng target_rng = Rng::ForStream(seed, 0);
  for (int i = 0; i < n; ++i) targets.push_back(ChainForward(chain, RandomChainQ(chain, target_rng), ws));
  std::vector<double> ms;
  int solved = 0;
  long iters = 0;
  VecX q(chain.dof());
  for (int i = 0; i < n; ++i) {
    Rng rng = Rng::ForStream(seed, 1000 + i);
    q = chain.MidQ();
    const auto t0 = std::chrono::steady_clock::now();
    const IkResult r = SolveIk(chain, targets[i], opt, rng, ws, &q);
    const auto t1 = std::chrono::steady_clock::now();
    ms.push_back(std::chrono::duration<double, std::milli>(t1 - t0).count());
    if (r.ok()) ++solved;
    iters += r.iterations;
  }
  std::vector<double> sorted = ms;
  std::sort(sorted.begin(), sorted.end());
  double mean = 0;
  for (double v : ms) mean += v;
  mean /= n;
  std::printf("| %s | %d | %d | %.2f%% | %.3f | %.3f | %.3f | %.1f |\n", label, chain.dof(), n,
              100.0 * solved / n, sorted[n / 2], mean, sorted[static_cast<size_t>(0.95 * n)],
              static_cast<double>(iters) / n);
}

}  // namespace

int main(int argc, char** argv) {
  const int n = argc > 1 ? std::atoi(argv[1]) : 2000;
  const std::string profile_path =
      argc > 2 ? argv[2] : std::string(BIGRASP_SOURCE_DIR) + "/data/robots/armar3/armar3.json";
  const RobotProfile profile = RobotProfile::Load(profile_path);
  IkOptions opt;  // defaults: 0.1 mm, 1 mrad
  std::printf("robot %s, %d targets per chain, tolerance %.2g m / %.2g rad, start at mid-range\n\n",
              profile.name().c_str(), n, opt.tol_position, opt.tol_rotation);
  std::printf("| chain | DoF | targets | success | median ms | mean ms | p95 ms | mean iterations |\n");
  std::printf("|---|---|---|---|---|---|---|---|\n");
  Run("left GCP -> right GCP (arms)", profile.ArmsChain(), n, 1, opt);
  Run("Center of Arms -> right GCP", profile.ArmChain(Side::kRight), n, 2, opt);
  Run("Center of Arms -> left GCP", profile.ArmChain(Side::kLeft), n, 3, opt);
  return 0;
}
