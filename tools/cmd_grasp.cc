// bigrasp grasp try: place a hand at a medial grasp candidate, close it on the object (Embree
// closing, grasp/hand_closing.h), print the contacts and, with two candidates (left and right
// hand), force closure and epsilon; optionally a picture of the closed hand(s) on the object.
#include <cmath>
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "core/error.h"
#include "geometry/mesh_io.h"
#include "grasp/hand_closing.h"
#include "grasp/wrench_space.h"
#include "medial/candidates.h"
#include "medial/medial_axis.h"
#include "planner/object_setup.h"
#include "planner/planner.h"
#include "render/camera.h"
#include "render/draw2d.h"
#include "render/image.h"
#include "render/renderer.h"
#include "render/scene.h"
#include "tools/commands.h"

namespace bigrasp::tools {
namespace {

struct TryArgs {
  std::string robot, object, png;
  double scale = 1.0;
  int candidate = 0, candidate2 = -1;
  double roll = 0.0, standoff = 0.0;
  uint64_t seed = 1;
  int samples = 20000;
  double mu = 0.5;
  int width = 1200, height = 900;
};

int RunTry(const TryArgs& a) {
  auto profile = std::make_shared<const RobotProfile>(RobotProfile::Load(a.robot));
  // The object as `plan` prepares it: medial axis, candidates with the smaller of the two hands'
  // radius limits.
  ObjectSetupOptions oopt;
  oopt.scale = a.scale;
  oopt.medial.num_samples = a.samples;
  oopt.seed = a.seed;
  const PreparedObject obj = PrepareObject(a.object, *profile, oopt);
  const TriangleMesh& mesh = obj.mesh;
  const std::vector<GraspCandidate>& cands = obj.candidates;
  const double max_radius = std::min(profile->hand(Side::kLeft).max_grasp_radius,
                                     profile->hand(Side::kRight).max_grasp_radius);
  std::printf("object %s: %zu triangles, %zu grasp candidates (max radius %.3f m, both hands)\n", a.object.c_str(),
              mesh.NumTriangles(), cands.size(), max_radius);
  auto check_index = [&](int k, const char* opt) {
    if (k < 0 || k >= static_cast<int>(cands.size())) {
      Fail("grasp try: ", opt, " ", k, " out of range; the object has ", cands.size(), " candidates (0..",
           static_cast<long>(cands.size()) - 1, ")");
    }
  };
  check_index(a.candidate, "--candidate");
  if (a.candidate2 >= 0) check_index(a.candidate2, "--candidate2");

  // The planner's own context: hand placement by its back-off ladder, torques about the centre of
  // mass, its friction and closing (no reachability map, no arms: only lines 10-12).
  PlannerOptions popt;
  popt.roll = a.roll;
  popt.standoff = a.standoff;
  popt.wrench.mu = a.mu;
  popt.use_reach_map = false;
  PlannerContext context(profile, mesh, cands, nullptr, popt);
  PlannerWorkspace ws(context);
  const bool bimanual = a.candidate2 >= 0;
  const PairEvaluation e = EvaluateCandidatePair(context, a.candidate, bimanual ? a.candidate2 : a.candidate, ws);
  const int num_hands = bimanual ? 2 : 1;
  for (int h = 0; h < num_hands; ++h) {
    const Side side = h == 0 ? Side::kLeft : Side::kRight;
    const int k = h == 0 ? a.candidate : a.candidate2;
    const HandModel& hand = context.hand(h);
    const GraspCandidate& c = cands[k];
    const Pose& X_OG = h == 0 ? e.X_OL : e.X_OR;
    const double standoff = (c.p_OG - X_OG.translation()).norm();
    if (!e.usable[h]) {
      std::printf("%s hand, candidate %d: the open hand collides with the object at every back-off (%.3f m .. "
                  "%.3f m); plan never uses it\n",
                  SideName(side), k, popt.standoff, popt.standoff + popt.max_backoffs * popt.backoff_step);
      return 2;
    }
    const ClosingResult& r = e.closing[h];
    std::printf("%s hand at candidate %d (%s, sphere radius %.4f m), back-off %.4f m: %zu contacts\n",
                SideName(side), k, c.type == GraspCandidate::kAxis ? "axis" : c.type == GraspCandidate::kPalm ? "palm" : "plane-rim", c.radius, standoff,
                r.contacts.size());
    std::printf("  hand joints:");
    for (int j = 0; j < hand.num_hand_joints(); ++j) {
      std::printf(" %s=%.3f", hand.hand_joints()[j].name.c_str(), r.hand_joint_values[j]);
    }
    std::printf("\n");
    for (const Contact& ct : r.contacts) {
      std::printf("  contact %-16s p_O (%.4f, %.4f, %.4f)  n_O (%.3f, %.3f, %.3f)\n",
                  profile->model().link(ct.link).name.c_str(), ct.p_O.x(), ct.p_O.y(), ct.p_O.z(), ct.n_O.x(),
                  ct.n_O.y(), ct.n_O.z());
    }
  }
  if (bimanual) {
    std::printf("bimanual grasp: %zu contacts, force closure %s, epsilon %.5f (mu %.2f, torques about the centre "
                "of mass, scale %.3f m)\n",
                e.contacts.size(), e.wrench.force_closure ? "yes" : "no", e.wrench.epsilon, a.mu,
                context.torque_scale());
  }
  if (!a.png.empty()) {
    render::Scene scene;
    scene.AddMesh(mesh, Pose::Identity(), Vec3(0.78, 0.78, 0.82), 0.55);
    const Vec3 hand_rgb[2] = {Vec3(0.95, 0.65, 0.25), Vec3(0.35, 0.6, 0.95)};
    const double diag = mesh.Bounds().sizes().norm();
    for (int h = 0; h < num_hands; ++h) {
      const HandModel& hand = context.hand(h);
      const VecX q = Eigen::Map<const VecX>(e.closing[h].hand_joint_values.data(), hand.num_hand_joints());
      scene.AddMesh(hand.MeshInG(q), h == 0 ? e.X_OL : e.X_OR, hand_rgb[h], 0.7, 0.5);
      for (const Contact& ct : e.closing[h].contacts) {
        scene.AddSphere(ct.p_O, 0.016 * diag, Vec3(0.9, 0.05, 0.05));
        scene.AddArrow(ct.p_O, ct.n_O, 0.15 * diag, 0.004 * diag, Vec3(0.1, 0.6, 0.15));
      }
    }
    Eigen::AlignedBox3d bounds = mesh.Bounds();
    bounds.extend(scene.Bounds());
    const Vec3 view(-0.55, 1.0, -0.45);
    const render::Camera cam = render::Camera::Fit(bounds, view, Vec3::UnitZ(), a.width, a.height);
    render::Image img = render::RenderScene(scene, cam);
    std::string title = "closed hand" + std::string(bimanual ? "s" : "") + " on " +
                        a.object.substr(a.object.find_last_of('/') + 1) + ": candidate " +
                        std::to_string(a.candidate) +
                        (bimanual ? " (left), " + std::to_string(a.candidate2) + " (right)" : "");
    render::DrawText(&img, 16, 16, title, Vec3(0.1, 0.1, 0.1), 2);
    render::DrawText(&img, 16, 40, "red: contact points, green: object normals", Vec3(0.3, 0.3, 0.3), 2);
    render::WritePng(img, a.png);
    std::printf("wrote %s\n", a.png.c_str());
  }
  return 0;
}

}  // namespace

void RegisterGraspCommands(CLI::App& app) {
  CLI::App* grasp = app.add_subcommand("grasp", "grasps: close hands on objects, grasp quality");
  grasp->require_subcommand(1);
  auto a = std::make_shared<TryArgs>();
  CLI::App* t = grasp->add_subcommand(
      "try", "place the left hand at medial candidate K as plan does (back-off ladder), close it, print contacts; "
             "with --candidate2 the right hand too, and force closure / epsilon of both hands' contacts about the "
             "centre of mass (plan's lines 10-12)");
  t->add_option("--robot", a->robot, "robot profile JSON")->required();
  t->add_option("--object", a->object, "object mesh file")->required();
  t->add_option("--scale", a->scale, "uniform object scale (after the file's unit)")->capture_default_str();
  t->add_option("--candidate", a->candidate, "single-hand candidate index for the left hand")->required();
  t->add_option("--candidate2", a->candidate2, "candidate index for the right hand (bimanual)");
  t->add_option("--roll", a->roll, "roll of the hands about the approach (rad), as plan's")->capture_default_str();
  t->add_option("--standoff", a->standoff,
                "first back-off of the grasp frame (m); then 5 mm steps while the open hand collides, as plan's")
      ->capture_default_str();
  t->add_option("--samples", a->samples, "surface samples of the medial axis")->capture_default_str();
  t->add_option("--seed", a->seed, "seed of the medial axis sampling")->capture_default_str();
  t->add_option("--mu", a->mu, "friction coefficient of the wrench space")->capture_default_str();
  t->add_option("--png", a->png, "write a picture of the closed hand(s)");
  t->callback([a] { SetAction([a] { return RunTry(*a); }); });
}

}  // namespace bigrasp::tools
