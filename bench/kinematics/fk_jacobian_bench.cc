// FK and Jacobian timings of the ARMAR-III chains (Google Benchmark).
#include <benchmark/benchmark.h>

#include "kinematics/chain.h"
#include "kinematics/robot_profile.h"

using namespace bigrasp;

namespace {

const RobotProfile& Armar3() {
  static const RobotProfile profile =
      RobotProfile::Load(std::string(BIGRASP_SOURCE_DIR) + "/data/robots/armar3/armar3.json");
  return profile;
}

void BM_ArmsChainForward(benchmark::State& state) {
  const Chain chain = Armar3().ArmsChain();
  ChainWorkspace ws(chain);
  VecX q = chain.MidQ();
  for (auto _ : state) {
    q[0] += 1e-9;
    benchmark::DoNotOptimize(ChainForward(chain, q, ws));
  }
}
BENCHMARK(BM_ArmsChainForward);

void BM_ArmsChainJacobian(benchmark::State& state) {
  const Chain chain = Armar3().ArmsChain();
  ChainWorkspace ws(chain);
  VecX q = chain.MidQ();
  Mat6X J(6, chain.dof());
  Pose X;
  for (auto _ : state) {
    q[0] += 1e-9;
    ChainJacobian(chain, q, ws, &J, &X);
    benchmark::DoNotOptimize(J.data());
  }
}
BENCHMARK(BM_ArmsChainJacobian);

void BM_ArmChainJacobian(benchmark::State& state) {
  const Chain chain = Armar3().ArmChain(Side::kRight);
  ChainWorkspace ws(chain);
  VecX q = chain.MidQ();
  Mat6X J(6, chain.dof());
  for (auto _ : state) {
    q[0] += 1e-9;
    ChainJacobian(chain, q, ws, &J);
    benchmark::DoNotOptimize(J.data());
  }
}
BENCHMARK(BM_ArmChainJacobian);

void BM_RobotForwardKinematics(benchmark::State& state) {
  const RobotModel& model = Armar3().model();
  VecX q = model.ZeroQ();
  std::vector<Pose> X_BK(model.num_links());
  for (auto _ : state) {
    q[0] += 1e-9;
    model.ForwardKinematics(q, &X_BK);
    benchmark::DoNotOptimize(X_BK.data());
  }
}
BENCHMARK(BM_RobotForwardKinematics);

}  // namespace

BENCHMARK_MAIN();
