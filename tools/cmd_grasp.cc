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
#include "raycast/ray_scene.h"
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
  double roll = 0.0;
  uint64_t seed = 1;
  int samples = 20000;
  double mu = 0.5;
  int width = 1200, height = 900;
};

struct PlacedHand {
  Side side;
  int candidate;
  Pose X_OG;
  double standoff = 0;
  ClosingResult closing;
};

// Moves the open hand from outside along the candidate's approach towards the approach point until
// it would touch the object ("approach until contact"), 1 mm steps. Returns false if every
// standoff collides.
bool Approach(const HandModel& hand, const GraspCandidate& c, double roll, const MeshCollider& collider,
              const RayScene& scene, double max_standoff, PlacedHand* out) {
  double last_free = -1;
  for (double s = max_standoff; s >= 0.0; s -= 0.001) {
    if (HandCollidesOpen(hand, collider, CandidateGraspFrame(c, s, roll), &scene)) break;
    last_free = s;
  }
  if (last_free < 0) return false;
  out->standoff = last_free;
  out->X_OG = CandidateGraspFrame(c, last_free, roll);
  return true;
}

int RunTry(const TryArgs& a) {
  const RobotProfile profile = RobotProfile::Load(a.robot);
  MeshLoadOptions lo;
  lo.scale = a.scale;
  const TriangleMesh mesh = LoadMesh(a.object, lo);
  MedialOptions mo;
  mo.num_samples = a.samples;
  const MedialAxis axis = ComputeMedialAxis(mesh, mo, a.seed);
  CandidateOptions co;
  co.max_radius = profile.hand(Side::kLeft).max_grasp_radius;
  const std::vector<GraspCandidate> cands = ComputeCandidates(axis, co);
  std::printf("object %s: %zu triangles, %zu grasp candidates (max radius %.3f m)\n", a.object.c_str(),
              mesh.NumTriangles(), cands.size(), co.max_radius);
  auto check_index = [&](int k, const char* opt) {
    if (k < 0 || k >= static_cast<int>(cands.size())) {
      Fail("grasp try: ", opt, " ", k, " out of range; the object has ", cands.size(), " candidates (0..",
           static_cast<long>(cands.size()) - 1, ")");
    }
  };
  check_index(a.candidate, "--candidate");
  if (a.candidate2 >= 0) check_index(a.candidate2, "--candidate2");

  const MeshCollider collider(mesh);
  const ClosingObject object(mesh);
  const double max_standoff = mesh.Bounds().sizes().norm();
  std::vector<PlacedHand> hands;
  std::vector<std::unique_ptr<HandModel>> models;
  std::vector<Contact> all_contacts;
  for (int h = 0; h < (a.candidate2 >= 0 ? 2 : 1); ++h) {
    PlacedHand ph;
    ph.side = h == 0 ? Side::kLeft : Side::kRight;
    ph.candidate = h == 0 ? a.candidate : a.candidate2;
    models.push_back(std::make_unique<HandModel>(HandModel::Build(profile, ph.side)));
    const HandModel& hand = *models.back();
    const GraspCandidate& c = cands[ph.candidate];
    if (!Approach(hand, c, a.roll, collider, object.rays(), max_standoff, &ph)) {
      std::printf("%s hand, candidate %d: the open hand collides at every standoff\n", SideName(ph.side),
                  ph.candidate);
      return 2;
    }
    HandClosingWorkspace ws(hand);
    ph.closing = CloseHandFast(hand, object, ph.X_OG, &ws);
    std::printf("%s hand at candidate %d (%s, sphere radius %.4f m), standoff %.4f m: %zu contacts\n",
                SideName(ph.side), ph.candidate, c.type == GraspCandidate::kAxis ? "axis" : "plane-rim", c.radius,
                ph.standoff, ph.closing.contacts.size());
    std::printf("  hand joints:");
    for (int j = 0; j < hand.num_hand_joints(); ++j) {
      std::printf(" %s=%.3f", hand.hand_joints()[j].name.c_str(), ph.closing.hand_joint_values[j]);
    }
    std::printf("\n");
    for (size_t k = 0; k < ph.closing.contacts.size(); ++k) {
      const Contact& ct = ph.closing.contacts[k];
      std::printf("  contact %-16s p_O (%.4f, %.4f, %.4f)  n_O (%.3f, %.3f, %.3f)\n",
                  profile.model().link(ct.link).name.c_str(), ct.p_O.x(), ct.p_O.y(), ct.p_O.z(), ct.n_O.x(),
                  ct.n_O.y(), ct.n_O.z());
      all_contacts.push_back(ct);
    }
    hands.push_back(ph);
  }
  if (hands.size() == 2) {
    Vec3 c_O = Vec3::Zero();
    for (const Vec3& v : mesh.vertices) c_O += v;
    c_O /= static_cast<double>(mesh.vertices.size());
    double rho = 0;
    for (const Vec3& v : mesh.vertices) rho = std::max(rho, (v - c_O).norm());
    WrenchSpaceOptions wo;
    wo.mu = a.mu;
    const WrenchSpaceResult w = EvaluateGraspWrenchSpace(all_contacts, c_O, rho, wo, nullptr);
    std::printf("bimanual grasp: %zu contacts, force closure %s, epsilon %.5f (mu %.2f, torque scale %.3f m)\n",
                all_contacts.size(), w.force_closure ? "yes" : "no", w.epsilon, a.mu, rho);
  }
  if (!a.png.empty()) {
    render::Scene scene;
    scene.AddMesh(mesh, Pose::Identity(), Vec3(0.78, 0.78, 0.82), 0.55);
    const Vec3 hand_rgb[2] = {Vec3(0.95, 0.65, 0.25), Vec3(0.35, 0.6, 0.95)};
    const double diag = mesh.Bounds().sizes().norm();
    for (size_t h = 0; h < hands.size(); ++h) {
      const HandModel& hand = *models[h];
      const VecX q = Eigen::Map<const VecX>(hands[h].closing.hand_joint_values.data(), hand.num_hand_joints());
      scene.AddMesh(hand.MeshInG(q), hands[h].X_OG, hand_rgb[h], 0.7, 0.5);
      for (const Contact& ct : hands[h].closing.contacts) {
        scene.AddSphere(ct.p_O, 0.016 * diag, Vec3(0.9, 0.05, 0.05));
        scene.AddArrow(ct.p_O, ct.n_O, 0.15 * diag, 0.004 * diag, Vec3(0.1, 0.6, 0.15));
      }
    }
    Eigen::AlignedBox3d bounds = mesh.Bounds();
    bounds.extend(scene.Bounds());
    const Vec3 view(-0.55, 1.0, -0.45);
    const render::Camera cam = render::Camera::Fit(bounds, view, Vec3::UnitZ(), a.width, a.height);
    render::Image img = render::RenderScene(scene, cam);
    std::string title = "closed hand" + std::string(hands.size() > 1 ? "s" : "") + " on " + a.object.substr(a.object.find_last_of('/') + 1) +
                        ": candidate " + std::to_string(a.candidate) +
                        (hands.size() > 1 ? " (left), " + std::to_string(a.candidate2) + " (right)" : "");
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
      "try", "place a hand at medial candidate K (approach until contact), close it, print contacts; with "
             "--candidate2 the right hand too, and force closure / epsilon of both hands' contacts");
  t->add_option("--robot", a->robot, "robot profile JSON")->required();
  t->add_option("--object", a->object, "object mesh file")->required();
  t->add_option("--scale", a->scale, "uniform object scale (after the file's unit)")->capture_default_str();
  t->add_option("--candidate", a->candidate, "single-hand candidate index for the left hand")->required();
  t->add_option("--candidate2", a->candidate2, "candidate index for the right hand (bimanual)");
  t->add_option("--roll", a->roll, "roll of the hands about the approach (rad)")->capture_default_str();
  t->add_option("--samples", a->samples, "surface samples of the medial axis")->capture_default_str();
  t->add_option("--seed", a->seed, "seed of the medial axis sampling")->capture_default_str();
  t->add_option("--mu", a->mu, "friction coefficient of the wrench space")->capture_default_str();
  t->add_option("--png", a->png, "write a picture of the closed hand(s)");
  t->callback([a] { SetAction([a] { return RunTry(*a); }); });
}

}  // namespace bigrasp::tools
