// Hand closing benchmark (documented harness, docs/bench/hand.md): for grasp frames near three
// objects (the test vase, a box, the YCB cracker box), the time to close one ARMAR-III hand with the
// Embree path (CloseHandFast with object feature points, and rays only) and with the stepwise exact
// reference (CloseHandReference, 0.01 rad), the speed-up and their agreement.
// Times: CPU time of the benchmark thread. Usage: bench_hand [--no-cull] [poses per object = 200] [sample spacing in m = 0.004]
// --no-cull: the ClosingObject is built without its distance bound (ClosingObjectOptions::distance_bound
// = false), so the "fast" columns are the unculled path (every leading sample casts every chord).
#include <algorithm>
#include <ctime>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <string>
#include <vector>

#include "core/rng.h"
#include "geometry/mesh_io.h"
#include "geometry/primitives.h"
#include "grasp/hand_closing.h"
#include "raycast/ray_scene.h"

using namespace bigrasp;

namespace {

TriangleMesh MakeVase() {
  std::vector<Eigen::Vector2d> profile = {{0.0, 0.0},   {0.045, 0.0},  {0.06, 0.04}, {0.062, 0.08},
                                          {0.05, 0.13}, {0.032, 0.17}, {0.03, 0.2},  {0.04, 0.24},
                                          {0.0, 0.24}};
  return MakeRevolution(profile, 48);
}

std::vector<Pose> NearPoses(const HandModel& hand, const MeshCollider& collider, const RayScene& scene, int count,
                            uint64_t seed) {
  const TriangleMesh& mesh = collider.mesh();
  std::vector<double> cum(mesh.NumTriangles());
  double total = 0;
  for (size_t t = 0; t < mesh.NumTriangles(); ++t) cum[t] = total += 0.5 * mesh.FaceNormalScaled(t).norm();
  std::vector<Pose> out;
  for (uint64_t k = 0; static_cast<int>(out.size()) < count && k < 20ull * count; ++k) {
    Rng rng = Rng::ForStream(seed, k);
    const size_t t = std::lower_bound(cum.begin(), cum.end(), rng.Uniform() * total) - cum.begin();
    double u = rng.Uniform(), w = rng.Uniform();
    if (u + w > 1) u = 1 - u, w = 1 - w;
    const Vec3 p = mesh.Corner(t, 0) + u * (mesh.Corner(t, 1) - mesh.Corner(t, 0)) +
                   w * (mesh.Corner(t, 2) - mesh.Corner(t, 0));
    const Vec3 n = mesh.FaceNormalScaled(t).normalized();
    const Vec3 z = -n;
    const Vec3 y = Eigen::AngleAxisd(rng.Uniform(0, 2 * M_PI), z) * z.unitOrthogonal();
    Pose X_OG = Pose::Identity();
    X_OG.linear() << y.cross(z), y, z;
    X_OG.translation() = p + rng.Uniform(-0.01, 0.03) * n;
    if (!HandCollidesOpen(hand, collider, X_OG, &scene)) out.push_back(X_OG);
  }
  return out;
}

// Times are CPU time of this thread: on a shared machine the wall time also counts the time the
// thread waited for a core (the page header records the load average).
double ThreadCpuSeconds() {
  timespec t{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
}

}  // namespace

int main(int argc, char** argv) {
  ClosingObjectOptions object_options;
  std::vector<char*> args;
  for (int i = 0; i < argc; ++i) {
    if (std::string(argv[i]) == "--no-cull")
      object_options.distance_bound = false;
    else
      args.push_back(argv[i]);
  }
  argc = static_cast<int>(args.size());
  argv = args.data();
  const int count = argc > 1 ? std::atoi(argv[1]) : 200;
  const RobotProfile profile = RobotProfile::Load(BIGRASP_SOURCE_DIR "/data/robots/armar3/armar3.json");
  HandModelOptions ho;
  if (argc > 2) ho.sample_spacing = std::atof(argv[2]);
  const HandModel hands[2] = {HandModel::Build(profile, Side::kLeft, ho), HandModel::Build(profile, Side::kRight, ho)};
  std::printf("hand: %s, %d fingers, %d finger joints, %d surface samples on moving links (spacing %g m)\n",
              profile.name().c_str(), hands[0].num_fingers(), hands[0].num_finger_joints(), hands[0].num_samples(),
              ho.sample_spacing);
  std::printf("culling (distance bound of the ClosingObject): %s\n\n", object_options.distance_bound ? "on" : "off");
  struct Obj {
    std::string name;
    TriangleMesh mesh;
  };
  std::vector<Obj> objects = {{"vase (revolution, 48 segments)", MakeVase()},
                              {"box 6 x 10 x 16 cm", MakeBox(Vec3(0.06, 0.1, 0.16))}};
  const std::string ycb = std::string(BIGRASP_SHARED_DATA) + "/objects/ycb_003_cracker_box.obj";
  if (std::ifstream(ycb)) objects.push_back({"ycb_003_cracker_box (16k faces)", LoadMesh(ycb)});
  std::printf("| object | poses | fast: CPU us/hand | rays/hand | fast rays-only: CPU us/hand | reference: CPU ms/hand | "
              "speed-up | fingers within 1 step | contacts within 2 mm | both hands fast: CPU us |\n");
  std::printf("|---|---|---|---|---|---|---|---|---|---|\n");
  for (const Obj& o : objects) {
    const MeshCollider collider(o.mesh);
    const RayScene scene(o.mesh);
    const ClosingObject object(o.mesh, object_options);
    if (object_options.distance_bound && !object.distance())
      std::fprintf(stderr, "%s: no distance bound (%s); this row runs unculled\n", o.name.c_str(),
                   object.distance_note().c_str());
    std::vector<Pose> poses[2];
    for (int s = 0; s < 2; ++s) poses[s] = NearPoses(hands[s], collider, scene, count / 2, 100 + s);
    HandClosingWorkspace ws(hands[0]);
    ClosingResult r;
    r.contacts.reserve(64);
    r.contact_hand_link.reserve(64);
    double t_fast = 0, t_rays = 0, t_ref = 0;
    long rays = 0;
    int n = 0, fingers = 0, fingers_ok = 0, contacts = 0, contacts_ok = 0;
    const int reps = 20;
    for (int s = 0; s < 2; ++s) {
      for (const Pose& X_OG : poses[s]) {
        double a = ThreadCpuSeconds();
        for (int k = 0; k < reps; ++k) CloseHandFast(hands[s], object, X_OG, &ws, &r);
        double b = ThreadCpuSeconds();
        t_fast += (b - a) / reps;
        rays += r.queries;
        const ClosingResult fast = r;
        a = ThreadCpuSeconds();
        for (int k = 0; k < reps; ++k) CloseHandFast(hands[s], scene, X_OG, &ws, &r);
        b = ThreadCpuSeconds();
        t_rays += (b - a) / reps;
        a = ThreadCpuSeconds();
        ReferenceClosingOptions ro;
        ro.feature_points_O = &object.feature_points();
        const ClosingResult ref = CloseHandReference(hands[s], collider, X_OG, ro);
        b = ThreadCpuSeconds();
        t_ref += b - a;
        ++n;
        for (int f = 0; f < hands[s].num_fingers(); ++f) {
          bool ok = true;
          for (int j = 0; j < hands[s].num_hand_joints(); ++j) {
            const HandJoint& hj = hands[s].hand_joints()[j];
            if (hj.finger != f) continue;
            const double tol = (hj.prismatic ? 0.0011 : 0.011) * std::max(1.0, std::abs(hj.multiplier));
            ok = ok && std::abs(fast.hand_joint_values[j] - ref.hand_joint_values[j]) <= tol;
          }
          ++fingers;
          fingers_ok += ok;
        }
        for (size_t c = 0; c < fast.contacts.size(); ++c) {
          ++contacts;
          for (size_t d = 0; d < ref.contacts.size(); ++d) {
            if (ref.contact_hand_link[d] == fast.contact_hand_link[c] &&
                (ref.contacts[d].p_O - fast.contacts[c].p_O).norm() <= 0.002) {
              ++contacts_ok;
            }
          }
        }
      }
    }
    // Both hands at once (one pose each), as in the planner's grasp evaluation.
    const int pairs = static_cast<int>(std::min(poses[0].size(), poses[1].size()));
    const double a = ThreadCpuSeconds();
    for (int k = 0; k < 5; ++k) {
      for (int p = 0; p < pairs; ++p) {
        CloseHandFast(hands[0], object, poses[0][p], &ws, &r);
        CloseHandFast(hands[1], object, poses[1][p], &ws, &r);
      }
    }
    const double t_both = (ThreadCpuSeconds() - a) / (5.0 * pairs);
    std::printf("| %s | %d | %.0f | %.0f | %.0f | %.2f | %.0fx | %.1f%% | %.1f%% | %.0f |\n", o.name.c_str(), n,
                1e6 * t_fast / n, double(rays) / n, 1e6 * t_rays / n, 1e3 * t_ref / n, t_ref / t_fast,
                100.0 * fingers_ok / fingers, 100.0 * contacts_ok / std::max(1, contacts), 1e6 * t_both);
  }
  return 0;
}
