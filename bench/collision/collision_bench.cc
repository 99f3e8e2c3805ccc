// One bimanual configuration check: 30 robot bodies (two 15-link "arms" of capsules, boxes and
// cylinders, 6 cm apart, adjacent pairs ignored) vs a 10,240-triangle torus object: SetPoses + self-collision + robot-vs-object.
// Paper: 2.5 ms per bimanual configuration. Run: build/bench/bench_collision
#include <benchmark/benchmark.h>

#include "collision/collision.h"
#include "collision/robot_collision.h"
#include "kinematics/robot_profile.h"
#include "core/rng.h"
#include "geometry/primitives.h"

namespace bigrasp {
namespace {

constexpr int kBodiesPerArm = 15;

struct Scene {
  CollisionWorld world;
  std::vector<std::vector<Pose>> configs;
  int object_body = 0;
};

Scene MakeScene() {
  Scene s;
  for (int arm = 0; arm < 2; ++arm)
    for (int k = 0; k < kBodiesPerArm; ++k) {
      const int body = arm * kBodiesPerArm + k;
      CollisionGeometry g = (k % 3 == 0)   ? CollisionGeometry::Capsule(0.03, 0.04)
                            : (k % 3 == 1) ? CollisionGeometry::Box(Vec3(0.05, 0.04, 0.06))
                                           : CollisionGeometry::Cylinder(0.03, 0.06);
      s.world.AddShape(g, body, 0);
      if (k > 0) s.world.IgnorePair(body, body - 1);  // adjacent links
    }
  s.object_body = 2 * kBodiesPerArm;
  const TriangleMesh torus = MakeTorus(0.1, 0.04, 160, 32);  // 10,240 triangles
  s.world.AddShape(CollisionGeometry::FromMesh(torus), s.object_body, 1);
  // Configurations: each arm a chain of links marching from its shoulder (+-0.5 m in y) towards the
  // object at the origin with random bends; the last links end near the torus, some touching it.
  for (int c = 0; c < 64; ++c) {
    Rng rng = Rng::ForStream(3, c);
    std::vector<Pose> X(s.world.num_bodies(), Pose::Identity());
    for (int arm = 0; arm < 2; ++arm) {
      Vec3 p(rng.Uniform(-0.05, 0.05), arm == 0 ? 0.95 : -0.95, rng.Uniform(0.0, 0.1));
      Vec3 dir = Vec3(0, arm == 0 ? -1 : 1, 0);
      for (int k = 0; k < kBodiesPerArm; ++k) {
        dir = (dir + 0.15 * rng.UnitVector()).normalized();
        p += 0.06 * dir;
        Pose& Xk = X[arm * kBodiesPerArm + k];
        Xk.linear() = Eigen::Quaterniond::FromTwoVectors(Vec3::UnitZ(), dir).toRotationMatrix();
        Xk.translation() = p;
      }
    }
    s.configs.push_back(X);
  }
  return s;
}

void BM_BimanualConfiguration(benchmark::State& state) {
  const Scene s = MakeScene();
  CollisionWorldState ws(s.world);
  size_t i = 0;
  int self = 0, object = 0;
  for (auto _ : state) {
    ws.SetPoses(s.configs[i % s.configs.size()]);
    self += ws.AnyCollision(CollisionFilter::SelfCollision(0));
    object += ws.AnyCollision(CollisionFilter::Between(0, 1));
    ++i;
  }
  state.counters["self_frac"] = self / static_cast<double>(i);
  state.counters["object_frac"] = object / static_cast<double>(i);
}
BENCHMARK(BM_BimanualConfiguration)->Unit(benchmark::kMicrosecond);

void BM_CapsuleVsMesh(benchmark::State& state) {
  const CollisionGeometry mesh = CollisionGeometry::FromMesh(MakeTorus(0.1, 0.04, 160, 32));
  const CollisionGeometry capsule = CollisionGeometry::Capsule(0.04, 0.12);
  Rng rng(9);
  std::vector<Pose> poses;
  for (int k = 0; k < 64; ++k) {
    Pose X = Pose::Identity();
    X.linear() = rng.UniformRotation().toRotationMatrix();
    X.translation() = Vec3(rng.Uniform(-0.16, 0.16), rng.Uniform(-0.16, 0.16), rng.Uniform(-0.08, 0.08));
    poses.push_back(X);
  }
  size_t i = 0;
  int hits = 0;
  for (auto _ : state) {
    hits += Collide(capsule, poses[i % poses.size()], mesh, Pose::Identity());
    ++i;
  }
  state.counters["hit_frac"] = hits / static_cast<double>(i);
}
BENCHMARK(BM_CapsuleVsMesh)->Unit(benchmark::kMicrosecond);

// The bundled ARMAR-III (URDF collision shapes) with the 10k-triangle torus between its hands:
// SetConfiguration (FK + poses) + self-collision + robot-vs-object, random configurations inside
// the joint limits.
void BM_Armar3Configuration(benchmark::State& state) {
  const RobotProfile profile = RobotProfile::Load(std::string(BIGRASP_SOURCE_DIR) + "/data/robots/armar3/armar3.json");
  const CollisionGeometry object = CollisionGeometry::FromMesh(MakeTorus(0.1, 0.04, 160, 32));
  const RobotCollisionModel model = RobotCollisionModel::FromProfile(profile, &object);
  RobotCollisionState rs(model);
  const RobotModel& robot = profile.model();
  const Pose X_WL = profile.X_BG(Side::kLeft, robot.ZeroQ()), X_WR = profile.X_BG(Side::kRight, robot.ZeroQ());
  Pose X_WO = Pose::Identity();
  X_WO.translation() = 0.5 * (X_WL.translation() + X_WR.translation());
  std::vector<VecX> qs;
  for (int c = 0; c < 64; ++c) {
    Rng rng = Rng::ForStream(8, c);
    VecX q = robot.ZeroQ();
    for (int i = 0; i < robot.num_q(); ++i) {
      q[i] = q[i] + 0.3 * rng.Uniform(-1, 1) * (robot.q_upper()[i] - robot.q_lower()[i]) * 0.5;
      q[i] = std::min(robot.q_upper()[i], std::max(robot.q_lower()[i], q[i]));
    }
    qs.push_back(q);
  }
  size_t i = 0;
  int self = 0, hit = 0;
  for (auto _ : state) {
    rs.SetConfiguration(qs[i % qs.size()]);
    rs.SetObjectPose(X_WO);
    self += rs.SelfCollision();
    hit += rs.RobotObjectCollision();
    ++i;
  }
  state.counters["shapes"] = model.world().num_shapes();
  state.counters["self_frac"] = self / static_cast<double>(i);
  state.counters["object_frac"] = hit / static_cast<double>(i);
}
BENCHMARK(BM_Armar3Configuration)->Unit(benchmark::kMicrosecond);

}  // namespace
}  // namespace bigrasp

BENCHMARK_MAIN();
