#include "pipeline/run_spec.h"

#include "core/hash.h"
#include "core/rng.h"
#include "core/version.h"
#include "db/digest.h"

namespace bigrasp::pipeline {

using nlohmann::json;

namespace canonical {

json Ik(const IkOptions& o) {
  return {{"tol_position", o.tol_position},       {"tol_rotation", o.tol_rotation},
          {"max_iterations", o.max_iterations},   {"iterations_per_attempt", o.iterations_per_attempt},
          {"max_attempts", o.max_attempts},       {"rotation_weight", o.rotation_weight},
          {"damping_min", o.damping_min},         {"damping_max", o.damping_max},
          {"use_start", o.use_start}};
}

json Wrench(const WrenchSpaceOptions& o) {
  return {{"mu", o.mu},
          {"cone_edges", o.cone_edges},
          {"method", o.method == WrenchMethod::kExpandingPolytope ? "expanding_polytope" : "qhull"},
          {"max_polytope_facets", o.max_polytope_facets},
          {"gws_volume", o.compute_volume}};
}

json Reach(const ReachQuery& o) { return {{"min_count", o.min_count}, {"neighbours", o.neighbours}}; }

json Manip(const ManipOptOptions& o) {
  return {{"optimizer", ManipOptimizerName(o.optimizer)},
          {"delta", o.delta},
          {"max_iterations", o.max_iterations},
          {"step", o.step},
          {"min_step", o.min_step},
          {"fd_step", o.fd_step},
          {"resolve_ik", Ik(o.resolve.ik)}};
}

json Cluster(const ClusterOptions& o) {
  return {{"step_translation", o.step_translation},
          {"max_translation", o.max_translation},
          {"step_rotation", o.step_rotation},
          {"max_rotation", o.max_rotation},
          {"bisections", o.bisections},
          {"resolve_ik", Ik(o.resolve.ik)}};
}

json HandModel(const HandModelOptions& o) {
  return {{"sample_spacing", o.sample_spacing},
          {"sample_group_cell", o.sample_group_cell},
          {"sample_cluster_cell", o.sample_cluster_cell},
          {"cylinder_segments", o.cylinder_segments},
          {"sphere_subdivisions", o.sphere_subdivisions},
          {"seed", o.seed}};
}

json Closing(const HandClosingOptions& o) {
  return {{"fast_step_rad", o.fast_step_rad}, {"fast_step_m", o.fast_step_m},
          {"fine_step_rad", o.fine_step_rad}, {"fine_step_m", o.fine_step_m},
          {"backoff", o.backoff},             {"contact_depth", o.contact_depth}};
}

json Distance(const DistanceBoundOptions& o) {
  return {{"fine_cell", o.fine_cell},
          {"fine_band", o.fine_band},
          {"coarse_cell", o.coarse_cell},
          {"coarse_band", o.coarse_band},
          {"max_bytes", o.max_bytes}};
}

json ClosingObject(const ClosingObjectOptions& o) {
  return {{"sharp_angle", o.sharp_angle},
          {"feature_spacing", o.feature_spacing},
          {"distance_bound", o.distance_bound},
          {"distance", Distance(o.distance)}};
}

json Medial(const MedialOptions& o) {
  return {{"num_samples", o.num_samples},
          {"inside_threshold", o.inside_threshold},
          {"buried_threshold", o.buried_threshold},
          {"min_radius_factor", o.min_radius_factor},
          {"grid_cell", o.grid_cell}};
}

json Candidates(const CandidateOptions& o) {
  return {{"min_object_angle_deg", o.min_object_angle_deg},
          {"search_radius", o.search_radius},
          {"rho_axis", o.rho_axis},
          {"rho_plane", o.rho_plane},
          {"axis_directions", o.axis_directions},
          {"flipped", o.flipped},
          {"spacing", o.spacing},
          {"min_neighbors", o.min_neighbors},
          {"shell_rim_spacing", o.shell_rim_spacing},
          {"shell_rim_depth", o.shell_rim_depth}};
}

json PalmCandidates(const PalmCandidateOptions& o) {
  return {{"enabled", o.enabled},         {"spacing", o.spacing},
          {"min_width", o.min_width},     {"max_width", o.max_width},
          {"flat_radius", o.flat_radius}, {"flat_angle_deg", o.flat_angle_deg},
          {"mu", o.mu},                   {"directions", o.directions},
          {"max_candidates", o.max_candidates}};
}

json MeshRepair(const MeshRepairOptions& o) {
  return {{"orient", o.orient}, {"max_hole_area_fraction", o.max_hole_area_fraction},
          {"max_hole_edges", o.max_hole_edges}};
}

json PalmPlacement(const PalmPlacementOptions& o) {
  return {{"gap", o.gap}, {"patch_depth", o.patch_depth}, {"min_patch", o.min_patch},
          {"point_spacing", o.point_spacing}};
}

json Planner(const PlannerOptions& p) {
  return {{"reach_query", Reach(p.reach_query)},
          {"standoff", p.standoff},
          {"backoff_step", p.backoff_step},
          {"open_hand_clearance", p.open_hand_clearance},
          {"closing_first_max_candidates", p.closing_first_max_candidates},
          {"stored_contact_tolerance", p.stored_contact_tolerance},
          {"max_backoffs", p.max_backoffs},
          {"roll", p.roll},
          {"max_first_draws", p.max_first_draws},
          {"max_pairs", p.max_pairs},
          {"ik", Ik(p.ik)},
          {"wrench", Wrench(p.wrench)},
          {"manip", Manip(p.manip)},
          {"cluster", Cluster(p.cluster)},
          {"hand_model", HandModel(p.hand_model)},
          {"closing", Closing(p.closing)},
          {"closing_object", ClosingObject(p.closing_object)},
          {"palm_placement", PalmPlacement(p.palm)}};
}

json ObjectSetup(const ObjectSetupOptions& o) {
  json medial = Medial(o.medial);
  medial["seed"] = o.seed;
  return {{"medial", medial},
          {"candidates", Candidates(o.candidates)},
          {"palm_candidates", PalmCandidates(o.palm)},
          {"mesh_repair", MeshRepair(o.repair)}};
}

json Validate(const ValidateSpec& v) {
  return {{"protocol", v.protocol}, {"mass", v.mass}, {"density", v.density}, {"engine", "mujoco"}};
}

json Rest(const RestSpec& r) {
  return {{"poses", r.poses},
          {"pose", r.pose},
          {"h_min", r.h_min},
          {"h_max", r.h_max},
          {"split", "probability"},
          {"base_map", {{"file_sha256", r.base_map_sha256}}},
          {"projection", {{"sphere_divisions", r.projection.sphere_divisions},
                          {"yaw_steps", r.projection.yaw_steps},
                          {"min_count", r.projection.min_count}}},
          {"stable", {{"num_directions", r.stable.num_directions},
                      {"edge_margin", r.stable.edge_margin},
                      {"merge_distance", r.stable.merge_distance}}}};
}

}  // namespace canonical

json ArmsMapIdentity(const RunSpec& spec, const std::string& map_file_sha256) {
  if (!spec.use_reach_map) return "none";
  if (!spec.arms_map.empty()) return {{"file_sha256", map_file_sha256}};
  return {{"built", {{"samples", spec.map_samples}, {"seed", spec.seed}}}};
}

json CanonicalParams(const RunSpec& spec, const json& arms_map) {
  // The planner's and the object setup's keys at the top level (their key names since revision 1).
  json j = canonical::Planner(spec.planner);
  j.update(canonical::ObjectSetup(spec.object));
  j["bigrasp_version"] = Version();
  j["planner_revision"] = kPlannerRevision;
  j["arms_map"] = arms_map;
  j["use_reach_map"] = spec.use_reach_map;
  // Only with --rest, so that the identity of every run without it stays what it was.
  if (spec.rest.enabled()) j["rest"] = canonical::Rest(spec.rest);
  if (spec.validate.enabled) j["validate"] = canonical::Validate(spec.validate);
  return j;
}

std::string ParamsSha256(const json& params) { return db::ParamsSha256(params.dump()); }

uint64_t ObjectSeed(uint64_t run_seed, const std::string& object_name) {
  // FNV-1a over the name's bytes, then mixed with the run seed (core/rng.h's SplitMix64).
  uint64_t h = 0xcbf29ce484222325ull;
  for (const unsigned char c : object_name) h = (h ^ c) * 0x100000001b3ull;
  return Mix64(run_seed ^ Mix64(h));
}

}  // namespace bigrasp::pipeline
