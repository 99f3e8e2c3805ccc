// IK harness: for each chain, N random reachable targets (FK of uniform random joints within the
// limits), one SolveIk per target starting at mid-range, single thread. Prints a markdown table
// with success rate, per-solve thread CPU time and wall time, and iterations.
//
// Usage: bench_ik [N=2000] [profile=data/robots/armar3/armar3.json] [tolerance: m and rad, default
// 1e-4 m / 1e-3 rad]
#include <algorithm>
#include <chrono>
#include <ctime>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "core/pose.h"
#include "kinematics/ik.h"
#include "kinematics/robot_profile.h"

using namespace bigrasp;

namespace {

// Thread CPU time: robust against other processes on a shared machine (wall time is printed too).
double ThreadCpuMs() {
  timespec ts;
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return ts.tv_sec * 1e3 + ts.tv_nsec * 1e-6;
}

double Median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}
double Mean(const std::vector<double>& v) {
  double s = 0;
  for (double x : v) s += x;
  return s / v.size();
}
double Quantile(std::vector<double> v, double f) {
  std::sort(v.begin(), v.end());
  return v[static_cast<size_t>(f * (v.size() - 1))];
}

void Run(const char* label, const Chain& chain, int n, uint64_t seed, const IkOptions& opt) {
  ChainWorkspace ws(chain);
  std::vector<Pose> targets;
  Rng target_rng = Rng::ForStream(seed, 0);
  for (int i = 0; i < n; ++i) targets.push_back(ChainForward(chain, RandomChainQ(chain, target_rng), ws));
  std::vector<double> wall_ms, cpu_ms;
  int solved = 0, max_iters = 0;
  long iters = 0;
  VecX q(chain.dof());
  const VecX mid = chain.MidQ();
  for (int i = 0; i < n; ++i) {
    Rng rng = Rng::ForStream(seed, 1000 + i);
    q = mid;
    const double c0 = ThreadCpuMs();
    const auto t0 = std::chrono::steady_clock::now();
    const IkResult r = SolveIk(chain, targets[i], opt, rng, ws, &q);
    const auto t1 = std::chrono::steady_clock::now();
    cpu_ms.push_back(ThreadCpuMs() - c0);
    wall_ms.push_back(std::chrono::duration<double, std::milli>(t1 - t0).count());
    if (r.ok()) ++solved;
    iters += r.iterations;
    max_iters = std::max(max_iters, r.iterations);
  }
  std::printf("| %s | %d | %d | %.2f%% | %.4f | %.4f | %.4f | %.4f | %.4f | %.1f | %d |\n", label,
              chain.dof(), n, 100.0 * solved / n, Median(cpu_ms), Mean(cpu_ms), Quantile(cpu_ms, 0.99),
              Median(wall_ms), Mean(wall_ms), static_cast<double>(iters) / n, max_iters);
}

}  // namespace

int main(int argc, char** argv) {
  const int n = argc > 1 ? std::atoi(argv[1]) : 2000;
  const std::string profile_path =
      argc > 2 ? argv[2] : std::string(BIGRASP_SOURCE_DIR) + "/data/robots/armar3/armar3.json";
  const RobotProfile profile = RobotProfile::Load(profile_path);
  IkOptions opt;  // defaults: 0.1 mm, 1 mrad
  if (argc > 3) opt.tol_position = opt.tol_rotation = std::atof(argv[3]);
  std::printf("robot %s, %d targets per chain, tolerance %.2g m / %.2g rad, start at mid-range\n\n",
              profile.name().c_str(), n, opt.tol_position, opt.tol_rotation);
  std::printf("| chain | DoF | targets | success | median ms (cpu) | mean ms (cpu) | p99 ms (cpu) | median ms (wall) | mean ms (wall) | mean iterations | max iterations |\n");
  std::printf("|---|---|---|---|---|---|---|---|---|---|---|\n");
  Run("left GCP -> right GCP (arms)", profile.ArmsChain(), n, 1, opt);
  Run("Center of Arms -> right GCP", profile.ArmChain(Side::kRight), n, 2, opt);
  Run("Center of Arms -> left GCP", profile.ArmChain(Side::kLeft), n, 3, opt);
  return 0;
}
