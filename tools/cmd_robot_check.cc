// bigrasp robot check PROFILE [--png P]: closes each hand on test cylinders and boxes at its grasp
// frame, both hands on a test bar, samples self-collision; prints what it found and plain-word
// warnings about profiles that cannot work (robot_setup/robot_check.h, docs/robot_setup.md).
#include <algorithm>
#include <cstdio>
#include <memory>
#include <string>

#include "core/error.h"
#include "grasp/hand_model.h"
#include "robot_setup/robot_check.h"
#include "render/camera.h"
#include "render/draw2d.h"
#include "render/image.h"
#include "render/renderer.h"
#include "render/scene.h"
#include "tools/commands.h"

namespace bigrasp::tools {
namespace {

struct CheckArgs {
  std::string profile, png;
  int samples = 2000;
  uint64_t seed = 1;
  int threads = 0;
};

render::Image Panel(const TriangleMesh& object, const std::vector<const HandModel*>& hands,
                    const std::vector<Pose>& X_OG, const std::vector<const ClosingResult*>& closings,
                    const std::string& title, const std::string& subtitle) {
  render::Scene scene;
  scene.AddMesh(object, Pose::Identity(), Vec3(0.78, 0.78, 0.82), 0.5);
  const Vec3 rgb[2] = {Vec3(0.95, 0.65, 0.25), Vec3(0.35, 0.6, 0.95)};
  Eigen::AlignedBox3d bounds;
  for (size_t h = 0; h < hands.size(); ++h) {
    const VecX q = Eigen::Map<const VecX>(closings[h]->hand_joint_values.data(), hands[h]->num_hand_joints());
    const TriangleMesh m = hands[h]->MeshInG(q);
    scene.AddMesh(m, X_OG[h], rgb[hands[h]->side() == Side::kLeft ? 0 : 1], 0.85);
    for (const Vec3& v : m.vertices) bounds.extend(X_OG[h] * v);
    for (const Contact& c : closings[h]->contacts) {
      scene.AddSphere(c.p_O, 0.004, Vec3(0.9, 0.05, 0.05));
      scene.AddArrow(c.p_O, c.n_O, 0.03, 0.0012, Vec3(0.1, 0.6, 0.15));
    }
  }
  // Frame the hands (the test objects are long).
  Eigen::AlignedBox3d near = bounds;
  near.min().array() -= 0.03;
  near.max().array() += 0.03;
  bounds.extend(object.Bounds().intersection(near));
  const render::Camera cam = render::Camera::Fit(bounds, Vec3(-0.5, 1.0, -0.6), Vec3::UnitZ(), 520, 420);
  render::Image img = render::RenderScene(scene, cam);
  render::DrawText(&img, 8, 8, title, Vec3(0.05, 0.05, 0.05), 2);
  render::DrawText(&img, 8, 30, subtitle, Vec3(0.3, 0.3, 0.3), 1);
  return img;
}

int RunCheck(const CheckArgs& a) {
  const RobotProfile profile = RobotProfile::Load(a.profile);
  PrintWarnings(profile.warnings());
  RobotCheckOptions o;
  o.self_collision_samples = a.samples;
  o.seed = a.seed;
  o.threads = a.threads;
  std::printf("robot check %s (%s)\n", profile.name().c_str(), profile.profile_path().c_str());
  const RobotCheckReport rep = CheckRobot(profile, o);
  const HandModel hands[2] = {HandModel::Build(profile, Side::kLeft), HandModel::Build(profile, Side::kRight)};
  for (int h = 0; h < 2; ++h) {
    const HandCheck& hc = rep.hands[h];
    const HandModel& hand = hands[h];
    if (hc.palm_only) {
      std::printf("%s hand: palm-only (no finger joint): pressed by its palm on test cubes (the planner's palm "
                  "placement)\n", SideName(hc.side));
      for (const HandTrial& t : hc.trials) {
        std::printf("  %-34s %s: %zu patch contacts\n", t.object.c_str(), t.usable ? "pressed" : "NOT pressed",
                    t.closing.contacts.size());
      }
      continue;
    }
    std::printf("%s hand: %d finger group(s), %d hand joints (%d mimic), %d finger(s) with geometry; max grasp "
                "radius %.1f mm; finger surfaces converge at z = %.1f mm in the grasp frame, %.1f mm from its y axis\n",
                SideName(hc.side), hand.num_fingers(), hand.num_hand_joints(),
                static_cast<int>(std::count_if(hand.hand_joints().begin(), hand.hand_joints().end(),
                                               [](const HandJoint& j) { return j.mimic; })),
                hc.fingers, 1e3 * hc.max_grasp_radius, 1e3 * hc.converge_z, 1e3 * hc.nearest_axis_distance);
    for (int f = 0; f < hand.num_fingers(); ++f)
      std::printf("  group %-12s %s, actuators %zu\n", hand.finger_name(f).c_str(),
                  FingerCouplingName(hand.coupling(f)), hand.finger(f).size());
    for (const HandTrial& t : hc.trials) {
      if (!t.usable) {
        std::printf("  %-22s open hand collides at every back-off\n", t.object.c_str());
        continue;
      }
      std::string fingers;
      for (const std::string& f : t.fingers) fingers += (fingers.empty() ? "" : ", ") + f;
      std::printf("  %-22s back-off %4.1f mm: %zu contacts, fingers touching: %s\n", t.object.c_str(),
                  1e3 * t.backoff, t.closing.contacts.size(), fingers.empty() ? "none" : fingers.c_str());
    }
  }
  if (rep.bar_usable) {
    std::printf("both hands on a test %s: %zu + %zu contacts, force closure %s, epsilon %.4f\n",
                rep.bar_is_box ? "box (palms pressing opposite faces)" : "bar", rep.bar_closing[0].contacts.size(),
                rep.bar_closing[1].contacts.size(), rep.bar_force_closure ? "yes" : "no", rep.bar_epsilon);
  }
  std::printf("self-collision: default pose %s", rep.default_pose_pairs.empty() ? "free" : "COLLIDES");
  if (rep.samples > 0) {
    std::printf("; %d of %d random configurations of the %d joints the planner moves (%.1f %%) collide",
                rep.samples_colliding, rep.samples, rep.sampled_joints, 100.0 * rep.samples_colliding / rep.samples);
    for (size_t i = 0; i < rep.worst_pairs.size() && i < 5; ++i)
      std::printf("%s %s / %s %.1f %%", i ? "," : "; most often", rep.worst_pairs[i].first.first.c_str(),
                  rep.worst_pairs[i].first.second.c_str(), 100.0 * rep.worst_pairs[i].second / rep.samples);
  }
  std::printf("\n");
  for (const std::string& w : rep.warnings)
    std::printf("%s%s\n", w.rfind("note: ", 0) == 0 ? "" : "warning: ", w.c_str());

  if (!a.png.empty()) {
    std::vector<render::Image> panels;
    for (int h = 0; h < 2; ++h) {
      const HandCheck& hc = rep.hands[h];
      for (int kind = 0; kind < 2; ++kind) {  // the cylinder and the cube with the most contacts
        const HandTrial* best = nullptr;
        for (size_t k = kind; k < hc.trials.size(); k += 2) {
          const HandTrial& t = hc.trials[k];
          if (t.usable && (!best || t.closing.contacts.size() > best->closing.contacts.size())) best = &t;
        }
        if (!best) continue;
        panels.push_back(Panel(best->mesh_O, {&hands[h]}, {best->X_OG}, {&best->closing},
                               std::string(SideName(hc.side)) + " hand: " + best->object,
                               std::to_string(best->closing.contacts.size()) + " contacts"));
      }
    }
    if (rep.bar_usable) {
      panels.push_back(Panel(rep.bar_O, {&hands[0], &hands[1]}, {rep.X_OL, rep.X_OR},
                             {&rep.bar_closing[0], &rep.bar_closing[1]},
                             rep.bar_is_box ? "both hands: test box" : "both hands: test bar",
                             std::string("force closure ") + (rep.bar_force_closure ? "yes" : "no")));
    }
    if (panels.empty()) Fail("robot check: nothing to draw (every open hand collides)");
    render::WritePng(render::Tile(panels, 3, 6), a.png);
    std::printf("wrote %s\n", a.png.c_str());
  }
  std::printf("robot check: %s\n", rep.ok ? "passed" : "FAILED (see the warnings)");
  return rep.ok ? 0 : 1;
}

}  // namespace

void RegisterRobotCheckCommand(CLI::App& app) {
  CLI::App* robot = app.get_subcommand("robot");
  auto a = std::make_shared<CheckArgs>();
  CLI::App* check = robot->add_subcommand(
      "check", "Close each hand on test cylinders and boxes at its grasp frame, both hands on a test bar, sample "
               "self-collision; warn about profiles that cannot work (exit 1 if a check fails)");
  check->add_option("profile", a->profile, "Robot profile (JSON)")->required()->check(CLI::ExistingFile);
  check->add_option("--png", a->png, "Picture of the closed hands on the test objects");
  check->add_option("--samples", a->samples, "Random configurations checked for self-collision (0 = skip)")
      ->capture_default_str();
  check->add_option("--seed", a->seed, "Seed of the random configurations")->capture_default_str();
  check->add_option("--threads", a->threads, "Worker threads (0 = all cores)");
  check->callback([a] { SetAction([a] { return RunCheck(*a); }); });
}

}  // namespace bigrasp::tools
