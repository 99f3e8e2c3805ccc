// bigrasp object info | candidates | poses: mesh report, medial axis, single-hand grasp candidates, resting
// poses on a plane, pictures.
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "core/error.h"
#include "geometry/mesh_analysis.h"
#include "geometry/mesh_io.h"
#include "geometry/mesh_repair.h"
#include "geometry/stable_poses.h"
#include "grasp/palm_candidates.h"
#include "medial/candidates.h"
#include "medial/medial_axis.h"
#include "planner/planner.h"
#include "raycast/ray_scene.h"
#include "render/camera.h"
#include "render/colormap.h"
#include "render/draw2d.h"
#include "render/image.h"
#include "render/renderer.h"
#include "render/scene.h"
#include "tools/commands.h"

namespace bigrasp::tools {
namespace {

struct MeshArgs {
  std::string path;
  double scale = 1.0;
  double max_mb = 512;
  uint64_t max_triangles = MeshLoadOptions{}.max_triangles;
  bool no_repair = false;
  double max_hole_fraction = MeshRepairOptions{}.max_hole_area_fraction;
};

void AddMeshArgs(CLI::App* cmd, MeshArgs* a) {
  cmd->add_option("MESH", a->path, "mesh file: .obj .stl .ply .off .dae .gltf .glb")->required();
  cmd->add_option("--scale", a->scale, "uniform scale applied after the file's unit (metres)")->capture_default_str();
  cmd->add_option("--max-mb", a->max_mb, "refuse files larger than this (MiB)")->capture_default_str();
  cmd->add_option("--max-triangles", a->max_triangles,
                  "refuse meshes with more triangles (time and memory cap; decimate big scans)")
      ->capture_default_str();
  cmd->add_flag("--no-mesh-repair", a->no_repair,
                "the mesh as loaded: no outward orientation of inward-wound parts, no hole filling (plan's flag)");
  cmd->add_option("--max-hole-fraction", a->max_hole_fraction,
                  "fill a hole when its patch has at most this fraction of the mesh's area (plan's flag)")
      ->capture_default_str();
}

MeshRepairOptions RepairOptions(const MeshArgs& a) {
  if (!(a.max_hole_fraction >= 0 && a.max_hole_fraction <= 1))
    Fail("object: --max-hole-fraction must be in [0, 1] (got ", a.max_hole_fraction, ")");
  MeshRepairOptions r;
  r.orient = !a.no_repair;
  r.max_hole_area_fraction = a.no_repair ? 0.0 : a.max_hole_fraction;
  return r;
}

// The mesh as the planner sees it: loaded, then repaired (geometry/mesh_repair.h) unless
// --no-mesh-repair. `before` (may be null) receives the mesh as loaded.
TriangleMesh Load(const MeshArgs& a, MeshLoadStats* stats, MeshRepairReport* repair = nullptr,
                  TriangleMesh* before = nullptr) {
  MeshLoadOptions o;
  o.scale = a.scale;
  o.max_bytes = static_cast<uint64_t>(a.max_mb * 1024.0 * 1024.0);
  o.max_triangles = a.max_triangles;
  TriangleMesh mesh = LoadMesh(a.path, o, stats);
  if (before != nullptr) *before = mesh;
  const MeshRepairReport r = RepairObjectMesh(&mesh, RepairOptions(a));
  if (repair != nullptr) *repair = r;
  return mesh;
}

int RunInfo(const MeshArgs& a) {
  MeshLoadStats ls;
  MeshRepairReport repair;
  TriangleMesh loaded;
  const TriangleMesh mesh = Load(a, &ls, &repair, &loaded);
  const MeshReport r = AnalyzeMesh(loaded);
  const Vec3 lo = r.bounds.min(), hi = r.bounds.max(), size = r.bounds.sizes();
  std::printf("mesh:        %s (scale %g)\n", a.path.c_str(), a.scale);
  std::printf("triangles:   %zu (%d degenerate dropped), vertices %zu\n", r.num_triangles, ls.dropped_degenerate,
              r.num_vertices);
  std::printf("parts:       %d\n", r.parts);
  std::printf("bounds (m):  min (%.4f, %.4f, %.4f) max (%.4f, %.4f, %.4f) size %.4f x %.4f x %.4f\n", lo.x(), lo.y(),
              lo.z(), hi.x(), hi.y(), hi.z(), size.x(), size.y(), size.z());
  std::printf("edges:       %d open, %d non-manifold, %d inconsistently oriented\n", r.open_edges,
              r.non_manifold_edges, r.inconsistent_edges);
  std::printf("closed:      %s%s\n", r.closed ? "yes" : "no", r.closed && !r.outward ? " (some part inward)" : "");
  // After the repair: what the planner, the candidates and the re-check see.
  const MeshReport f = AnalyzeMesh(mesh);
  if (a.no_repair) {
    std::printf("repair:      none (--no-mesh-repair)\n");
  } else {
    for (const std::string& line : repair.Lines()) std::printf("repair:      %s\n", line.c_str());
    if (f.num_triangles != r.num_triangles || f.closed != r.closed || f.outward != r.outward) {
      std::printf("repaired:    %zu triangles, %d open edges, %d non-manifold, %d inconsistently oriented; closed: %s%s\n",
                  f.num_triangles, f.open_edges, f.non_manifold_edges, f.inconsistent_edges, f.closed ? "yes" : "no",
                  f.closed && !f.outward ? " (some part inward)" : "");
    }
  }
  if (f.closed) {
    std::printf("volume:      %.6g m^3%s\n", f.volume, f.parts > 1 ? " (sum over parts; overlaps count twice)" : "");
  } else {
    std::printf("volume:      undefined (mesh not closed)\n");
  }
  std::printf("area:        %.6g m^2\n", r.area);
  return 0;
}

struct CandidateArgs {
  MeshArgs mesh;
  uint64_t seed = 1;
  MedialOptions medial;
  CandidateOptions cand;
  bool no_flip = false;
  bool no_palm = false;
  std::string png, spheres_png, json;
  int width = 1200, height = 900;
  size_t png_max = 400;
  std::vector<double> view = {-0.55, 1.0, -0.45};
};

// Candidates as JSON: provenance, options, stats and one record per candidate (object frame O, metres).
void WriteCandidatesJson(const CandidateArgs& a, const MedialAxis& axis, const CandidateStats& st,
                         const std::vector<GraspCandidate>& cands) {
  FILE* f = std::fopen(a.json.c_str(), "w");
  if (f == nullptr) Fail("write candidates '", a.json, "': cannot open for writing");
  auto v3 = [](const Vec3& v) {
    char buf[96];
    std::snprintf(buf, sizeof buf, "[%.9g, %.9g, %.9g]", v.x(), v.y(), v.z());
    return std::string(buf);
  };
  std::string mesh_path;
  for (char ch : a.mesh.path) {
    if (ch == '"' || ch == '\\') mesh_path += '\\';
    mesh_path += ch;
  }
  std::fprintf(f, "{\n  \"mesh\": \"%s\", \"scale\": %.9g, \"seed\": %llu, \"samples\": %d,\n", mesh_path.c_str(),
               a.mesh.scale, static_cast<unsigned long long>(a.seed), a.medial.num_samples);
  std::fprintf(f,
               "  \"options\": {\"min_object_angle_deg\": %g, \"search_radius\": %.9g, \"rho_axis\": %g, "
               "\"rho_plane\": %g, \"max_radius\": %g, \"axis_directions\": %d, \"flipped\": %s, \"spacing\": %.9g},\n",
               a.cand.min_object_angle_deg, st.search_radius, a.cand.rho_axis, a.cand.rho_plane, a.cand.max_radius,
               a.cand.axis_directions, a.no_flip ? "false" : "true", st.spacing);
  std::fprintf(f, "  \"spheres\": %zu, \"axis_candidates\": %d, \"rim_candidates\": %d,\n  \"candidates\": [",
               axis.spheres.size(), st.axis_candidates, st.rim_candidates);
  for (size_t i = 0; i < cands.size(); ++i) {
    const GraspCandidate& c = cands[i];
    std::fprintf(f, "%s\n    {\"type\": \"%s\", \"p_OG\": %s, \"approach_O\": %s, \"orientation_O\": %s, \"sphere\": %d, "
                 "\"radius\": %.9g}",
                 i == 0 ? "" : ",",
                 c.type == GraspCandidate::kAxis ? "axis" : c.type == GraspCandidate::kPalm ? "palm" : "plane_rim",
                 v3(c.p_OG).c_str(),
                 v3(c.approach_O).c_str(), v3(c.orientation_O).c_str(), c.sphere, c.radius);
  }
  std::fprintf(f, "\n  ]\n}\n");
  if (std::fclose(f) != 0) Fail("write candidates '", a.json, "': write failed");
  std::printf("wrote %s\n", a.json.c_str());
}

// The object seen from `view`, translucent, with `extra` drawn into the scene by the caller.
render::Image Picture(const TriangleMesh& mesh, const render::Scene& scene, const CandidateArgs& a,
                      const std::string& title) {
  const Vec3 view(a.view[0], a.view[1], a.view[2]);
  Eigen::AlignedBox3d bounds = mesh.Bounds();
  bounds.extend(scene.Bounds());
  const render::Camera cam = render::Camera::Fit(bounds, view, Vec3::UnitZ(), a.width, a.height);
  render::Image img = render::RenderScene(scene, cam);
  render::DrawText(&img, 16, 16, title, Vec3(0.1, 0.1, 0.1), 2);
  return img;
}

int RunCandidates(const CandidateArgs& a) {
  MeshLoadStats ls;
  MeshRepairReport repair;
  const TriangleMesh mesh = Load(a.mesh, &ls, &repair);
  const MeshReport report = AnalyzeMesh(mesh);
  const MedialAxis axis = ComputeMedialAxis(mesh, a.medial, a.seed);
  CandidateOptions co = a.cand;
  co.flipped = !a.no_flip;
  CandidateStats st;
  std::vector<GraspCandidate> cands = ComputeCandidates(axis, co, &st);
  // A thin shell's open rims, as the planner adds them (PrepareObject).
  const std::vector<GraspCandidate> rims = ComputeShellRimCandidates(mesh, repair.open_loops, co, &st);
  cands.insert(cands.end(), rims.begin(), rims.end());
  // Palm candidates (grasp/palm_candidates.h) where the object is thicker than a hand can wrap, as
  // the planner adds them (PrepareObject): min width = twice the radius limit.
  PalmCandidateStats pst;
  if (!a.no_palm) {
    PalmCandidateOptions po;
    po.min_width = 2.0 * co.max_radius;
    const RayScene rays(mesh);
    const auto palms = ComputePalmCandidates(mesh, rays, po, &pst);
    cands.insert(cands.end(), palms.begin(), palms.end());
  }
  std::printf("mesh:        %s (scale %g): %zu triangles, %d parts, %s\n", a.mesh.path.c_str(), a.mesh.scale,
              mesh.NumTriangles(), report.parts, report.closed ? "closed" : "not closed");
  std::printf("medial axis: %zu samples (%d buried dropped, spacing %.4f m), %d Delaunay cells, %zu inscribed "
              "spheres (%d needed the winding number)\n",
              axis.samples.size(), axis.buried_samples, axis.sample_spacing, axis.delaunay_cells, axis.spheres.size(),
              axis.winding_queries);
  std::printf("spheres:     %d with object angle >= %g deg, %d of them thicker than max radius %.4f m\n", st.angle_ok,
              co.min_object_angle_deg, st.too_thick, co.max_radius);
  std::printf("search:      r_s = %.4f m, thinning cell %.4f m: %d axis, %d plane-rim, %d inside-plane, %d too few "
              "neighbours\n",
              st.search_radius, st.spacing, st.axis_spheres, st.rim_spheres, st.plane_spheres, st.few_neighbors);
  std::printf("candidates:  %zu total: %d axis, %d plane-rim, %d shell-rim (%d open rims), %d palm", cands.size(),
              st.axis_candidates, st.rim_candidates, st.shell_rim_candidates, st.shell_rims, pst.candidates);
  if (a.no_palm) {
    std::printf(" (--no-palm)\n");
  } else {
    std::printf(" (palm: %d surface points, %d flat over the palm, %d with an opposing wall %.3f-0.8 m away)\n",
                pst.points, pst.flat, pst.opposed, 2.0 * co.max_radius);
  }

  if (!a.json.empty()) WriteCandidatesJson(a, axis, st, cands);
  const double diag = mesh.Bounds().sizes().norm();
  if (!a.spheres_png.empty()) {
    // Fig. 3: centres of the spheres with a large object angle, coloured by radius (red small, blue large).
    render::Scene scene;
    scene.AddMesh(mesh, Pose::Identity(), Vec3(0.8, 0.8, 0.8), 0.25);
    const double min_angle = co.min_object_angle_deg * M_PI / 180.0;
    double rmin = 1e30, rmax = 0;
    std::vector<int> shown;
    for (size_t i = 0; i < axis.spheres.size(); ++i) {
      if (axis.spheres[i].object_angle < min_angle) continue;
      shown.push_back(static_cast<int>(i));
      rmin = std::min(rmin, axis.spheres[i].radius);
      rmax = std::max(rmax, axis.spheres[i].radius);
    }
    const size_t stride = std::max<size_t>(1, shown.size() / 30000);
    for (size_t k = 0; k < shown.size(); k += stride) {
      const MedialSphere& s = axis.spheres[shown[k]];
      scene.AddSphere(s.p_OS, 0.004 * diag, render::ColorMapRedToBlue(render::Normalize(s.radius, rmin, rmax)));
    }
    render::Image img = Picture(mesh, scene, a, "medial spheres (object angle >= " +
                                                    std::to_string(static_cast<int>(co.min_object_angle_deg)) +
                                                    " deg), colour = radius");
    if (!shown.empty()) {
      render::DrawColorBar(&img, a.width - 120, 60, 24, a.height / 2, render::ColorMapRedToBlue, rmin, rmax,
                           "radius (m)", 2);
    }
    render::WritePng(img, a.spheres_png);
    std::printf("wrote %s\n", a.spheres_png.c_str());
  }
  if (!a.png.empty()) {
    // Fig. 4: candidates; a line from outside along the approach vector to the approach point.
    render::Scene scene;
    scene.AddMesh(mesh, Pose::Identity(), Vec3(0.78, 0.78, 0.8), 0.35);
    // Flipped copies share their line; draw each (sphere, approach) once, at most --png-max of them.
    std::vector<const GraspCandidate*> drawn;
    for (size_t i = 0; i < cands.size(); ++i) {
      if (i > 0 && cands[i].sphere == cands[i - 1].sphere && cands[i].p_OG == cands[i - 1].p_OG &&
          cands[i].approach_O == cands[i - 1].approach_O)
        continue;
      drawn.push_back(&cands[i]);
    }
    const size_t stride = (drawn.size() + a.png_max - 1) / std::max<size_t>(1, a.png_max);
    const double len = std::min(0.06 * diag, 1.5 * st.search_radius);
    const Vec3 axis_rgb(0.85, 0.1, 0.1), rim_rgb(0.1, 0.35, 0.9), palm_rgb(0.1, 0.65, 0.2);
    size_t shown = 0;
    for (size_t i = 0; i < drawn.size(); i += std::max<size_t>(1, stride)) {
      const GraspCandidate& c = *drawn[i];
      ++shown;
      const Vec3& rgb = c.type == GraspCandidate::kAxis ? axis_rgb : c.type == GraspCandidate::kPalm ? palm_rgb : rim_rgb;
      scene.AddCylinder(c.p_OG - len * c.approach_O, c.p_OG, 0.0018 * diag, rgb);
      scene.AddSphere(c.p_OG, 0.004 * diag, rgb);
    }
    render::Image img = Picture(mesh, scene, a,
                                std::to_string(cands.size()) + " candidates: red axis (" +
                                    std::to_string(st.axis_candidates) + "), blue plane-rim (" +
                                    std::to_string(st.rim_candidates) + "), green palm (" +
                                    std::to_string(pst.candidates) + ")");
    render::DrawText(&img, 16, 40,
                     "approach vectors drawn: " + std::to_string(shown) + " (flipped copies share a line)",
                     Vec3(0.3, 0.3, 0.3), 2);
    render::WritePng(img, a.png);
    std::printf("wrote %s\n", a.png.c_str());
  }
  return 0;
}

struct PosesArgs {
  MeshArgs mesh;
  StablePoseOptions options;
  std::string png;
  int top = 6;
  int width = 480, height = 360;  // one panel
};

// One panel: the object resting on a grey plane in its support frame S (S = the picture's world), the
// support polygon outlined in red, the COM as a dark ball with a line down to its projection.
render::Image PosePanel(const TriangleMesh& mesh, const Vec3& p_OM_O, const StablePose& pose, int index,
                        const PosesArgs& a) {
  render::Scene scene;
  scene.AddMesh(mesh, pose.X_SO, Vec3(0.72, 0.76, 0.84), 0.8);  // translucent: the COM and polygon show
  Eigen::AlignedBox3d bounds_S;
  for (const Vec3& v : mesh.vertices) bounds_S.extend(pose.X_SO * v);
  const double diag = bounds_S.sizes().norm();
  const double half = 0.5 * std::max(bounds_S.sizes().x(), bounds_S.sizes().y()) + 0.25 * diag;
  const Vec3 c = bounds_S.center();
  TriangleMesh plane;
  plane.vertices = {{c.x() - half, c.y() - half, 0}, {c.x() + half, c.y() - half, 0}, {c.x() + half, c.y() + half, 0},
                    {c.x() - half, c.y() + half, 0}};
  plane.triangles = {{0, 1, 2}, {0, 2, 3}};
  scene.AddMesh(plane, Pose::Identity(), Vec3(0.86, 0.86, 0.82), 1.0, 0.0);
  for (size_t i = 0; i < pose.polygon_O.size(); ++i) {
    const Vec3 p = pose.X_SO * pose.polygon_O[i], q = pose.X_SO * pose.polygon_O[(i + 1) % pose.polygon_O.size()];
    scene.AddCylinder(p + Vec3(0, 0, 1e-3 * diag), q + Vec3(0, 0, 1e-3 * diag), 0.004 * diag, Vec3(0.85, 0.1, 0.1));
  }
  const Vec3 com_S = pose.X_SO * p_OM_O;
  scene.AddSphere(com_S, 0.012 * diag, Vec3(0.1, 0.1, 0.1));
  scene.AddCylinder(com_S, Vec3(0, 0, 1e-3 * diag), 0.002 * diag, Vec3(0.1, 0.1, 0.1));
  const render::Camera cam =
      render::Camera::Fit(scene.Bounds(), Vec3(-0.55, 1.0, -0.6), Vec3::UnitZ(), a.width, a.height);
  render::Image img = render::RenderScene(scene, cam);
  char title[128];
  std::snprintf(title, sizeof title, "#%d  p %.1f%%  h %.3f m", index, 100.0 * pose.probability, pose.com_height);
  render::DrawText(&img, 10, 10, title, Vec3(0.1, 0.1, 0.1), 2);
  return img;
}

int RunPoses(const PosesArgs& a) {
  MeshLoadStats ls;
  const TriangleMesh mesh = Load(a.mesh, &ls);
  const MeshReport report = AnalyzeMesh(mesh);
  const Vec3 com = ObjectCenterOfMass(mesh);
  const std::vector<StablePose> poses = ComputeStablePoses(mesh, com, a.options);
  std::printf("mesh:   %s (scale %g): %zu triangles, %s\n", a.mesh.path.c_str(), a.mesh.scale, mesh.NumTriangles(),
              report.closed ? "closed" : "not closed");
  std::printf("COM:    (%.4f, %.4f, %.4f) m in O (%s centroid)\n", com.x(), com.y(), com.z(),
              report.closed ? "solid" : "surface");
  std::printf("poses:  %zu stable faces of the convex hull; probabilities from %d drop directions\n", poses.size(),
              a.options.num_directions);
  std::printf("%5s %8s %10s %26s %12s %6s\n", "#", "prob(%)", "com_h(m)", "normal_O", "area(m^2)", "basin");
  for (size_t k = 0; k < poses.size(); ++k) {
    const StablePose& p = poses[k];
    // Rounding noise (-1e-17) would print as -0.0000.
    const Vec3 n = p.n_O.unaryExpr([](double x) { return std::abs(x) < 5e-5 ? 0.0 : x; });
    std::printf("%5zu %8.3f %10.5f   (%+.4f, %+.4f, %+.4f) %12.6g %6d\n", k, 100.0 * p.probability, p.com_height,
                n.x(), n.y(), n.z(), p.area, p.basin_faces);
  }
  if (!a.png.empty()) {
    std::vector<render::Image> panels;
    const int shown = std::min(static_cast<int>(poses.size()), std::max(1, a.top));
    for (int k = 0; k < shown; ++k) panels.push_back(PosePanel(mesh, com, poses[static_cast<size_t>(k)], k, a));
    if (panels.empty()) Fail("object poses '", a.mesh.path, "': no stable pose to draw");
    render::WritePng(render::Tile(panels, std::min(3, shown), 6), a.png);
    std::printf("wrote %s (%d poses)\n", a.png.c_str(), shown);
  }
  return 0;
}

}  // namespace

void RegisterObjectCommands(CLI::App& app) {
  CLI::App* object = app.add_subcommand("object", "objects: mesh report, medial axis, grasp candidates, resting poses");
  object->require_subcommand(1);

  auto info_args = std::make_shared<MeshArgs>();
  CLI::App* info = object->add_subcommand("info", "triangles, parts, bounding box, closed or not, volume");
  AddMeshArgs(info, info_args.get());
  info->callback([info_args] { SetAction([info_args] { return RunInfo(*info_args); }); });

  auto ca = std::make_shared<CandidateArgs>();
  CLI::App* cand = object->add_subcommand(
      "candidates", "medial axis (grid of medial spheres) and single-hand grasp candidates (paper III)");
  AddMeshArgs(cand, &ca->mesh);
  cand->add_option("--seed", ca->seed, "seed of the surface sampling")->capture_default_str();
  cand->add_option("--samples", ca->medial.num_samples, "surface samples for the Delaunay triangulation")
      ->capture_default_str();
  cand->add_option("--max-radius", ca->cand.max_radius,
                   "largest sphere radius the hand can close around (m); later from the robot profile")
      ->capture_default_str();
  cand->add_option("--search-radius", ca->cand.search_radius, "r_s for the PCA neighbourhood (m); 0 = auto")
      ->capture_default_str();
  cand->add_option("--min-angle", ca->cand.min_object_angle_deg, "minimum object angle (deg)")->capture_default_str();
  cand->add_option("--rho-axis", ca->cand.rho_axis, "lambda2/lambda1 at or below: symmetry axis")->capture_default_str();
  cand->add_option("--rho-plane", ca->cand.rho_plane, "lambda2/lambda1 at or below: plane rim")->capture_default_str();
  cand->add_option("--directions", ca->cand.axis_directions, "approach directions around an axis")
      ->capture_default_str();
  cand->add_option("--spacing", ca->cand.spacing, "thinning cell (m); 0 = r_s/2, negative = keep all")
      ->capture_default_str();
  cand->add_flag("--no-flip", ca->no_flip, "do not add copies with the orientation flipped");
  cand->add_flag("--no-palm", ca->no_palm, "only the paper's medial candidates (no palm candidates)");
  cand->add_option("--json", ca->json, "write the candidates (object frame, metres) as JSON");
  cand->add_option("--png", ca->png, "write a picture of the candidates (approach vectors as lines)");
  cand->add_option("--spheres-png", ca->spheres_png, "write a picture of the medial spheres coloured by radius");
  cand->add_option("--png-max", ca->png_max, "most approach vectors drawn in --png (evenly subsampled)")
      ->capture_default_str();
  cand->add_option("--width", ca->width, "picture width (pixels)")->capture_default_str();
  cand->add_option("--height", ca->height, "picture height (pixels)")->capture_default_str();
  cand->add_option("--view", ca->view, "viewing direction x,y,z (from the eye to the object)")
      ->expected(3)
      ->delimiter(',');
  cand->callback([ca] { SetAction([ca] { return RunCandidates(*ca); }); });

  auto pa = std::make_shared<PosesArgs>();
  CLI::App* poses = object->add_subcommand(
      "poses", "resting poses on a horizontal plane (stable convex-hull faces) and their probabilities");
  AddMeshArgs(poses, &pa->mesh);
  poses->add_option("--directions", pa->options.num_directions, "drop directions (Fibonacci sphere) for the probabilities")
      ->capture_default_str();
  poses->add_option("--margin", pa->options.edge_margin,
                    "the COM's projection must lie this far inside every edge of a stable face (m)")
      ->capture_default_str();
  poses->add_option("--merge", pa->options.merge_distance,
                    "merge hull facets within this distance of a neighbour's plane (m); 0 = coplanar only")
      ->capture_default_str();
  poses->add_option("--png", pa->png, "write a picture of the most probable poses resting on a plane");
  poses->add_option("--top", pa->top, "poses drawn in --png")->capture_default_str();
  poses->add_option("--width", pa->width, "panel width (pixels)")->capture_default_str();
  poses->add_option("--height", pa->height, "panel height (pixels)")->capture_default_str();
  poses->callback([pa] { SetAction([pa] { return RunPoses(*pa); }); });
}

}  // namespace bigrasp::tools
