#include "pipeline/run_spec.h"

#include "core/hash.h"
#include "core/rng.h"
#include "core/version.h"

namespace bigrasp::pipeline {
namespace {

using nlohmann::json;

json Ik(const IkOptions& o) {
  return {{"tol_position", o.tol_position},       {"tol_rotation", o.tol_rotation},
          {"max_iterations", o.max_iterations},   {"iterations_per_attempt", o.iterations_per_attempt},
          {"rotation_weight", o.rotation_weight}, {"damping_min", o.damping_min},
          {"damping_max", o.damping_max},         {"use_start", o.use_start}};
}

json Wrench(const WrenchSpaceOptions& o) {
  return {{"mu", o.mu},
          {"cone_edges", o.cone_edges},
          {"method", o.method == WrenchMethod::kExpandingPolytope ? "expanding_polytope" : "qhull"},
          {"max_polytope_facets", o.max_polytope_facets},
          {"gws_volume", o.compute_volume}};
}

}  // namespace

json ArmsMapIdentity(const RunSpec& spec, const std::string& map_file_sha256) {
  if (!spec.use_reach_map) return "none";
  if (!spec.arms_map.empty()) return {{"file_sha256", map_file_sha256}};
  return {{"built", {{"samples", spec.map_samples}, {"seed", spec.seed}}}};
}

json CanonicalParams(const RunSpec& spec, const json& arms_map) {
  const PlannerOptions& p = spec.planner;
  const ObjectSetupOptions& os = spec.object;
  json j;
  j["bigrasp_version"] = Version();
  j["planner_revision"] = kPlannerRevision;
  j["arms_map"] = arms_map;
  j["use_reach_map"] = spec.use_reach_map;
  j["reach_query"] = {{"min_count", p.reach_query.min_count}, {"neighbours", p.reach_query.neighbours}};
  j["standoff"] = p.standoff;
  j["backoff_step"] = p.backoff_step;
  j["open_hand_clearance"] = p.open_hand_clearance;
  j["closing_first_max_candidates"] = p.closing_first_max_candidates;
  j["stored_contact_tolerance"] = p.stored_contact_tolerance;
  j["max_backoffs"] = p.max_backoffs;
  j["roll"] = p.roll;
  j["max_first_draws"] = p.max_first_draws;
  j["max_pairs"] = p.max_pairs;
  j["ik"] = Ik(p.ik);
  j["wrench"] = Wrench(p.wrench);
  j["manip"] = {{"optimizer", ManipOptimizerName(p.manip.optimizer)},
                {"delta", p.manip.delta},
                {"max_iterations", p.manip.max_iterations},
                {"step", p.manip.step},
                {"min_step", p.manip.min_step},
                {"fd_step", p.manip.fd_step},
                {"resolve_ik", Ik(p.manip.resolve.ik)}};
  j["cluster"] = {{"step_translation", p.cluster.step_translation},
                  {"max_translation", p.cluster.max_translation},
                  {"step_rotation", p.cluster.step_rotation},
                  {"max_rotation", p.cluster.max_rotation},
                  {"bisections", p.cluster.bisections},
                  {"resolve_ik", Ik(p.cluster.resolve.ik)}};
  j["hand_model"] = {{"sample_spacing", p.hand_model.sample_spacing},
                     {"sample_group_cell", p.hand_model.sample_group_cell},
                     {"sample_cluster_cell", p.hand_model.sample_cluster_cell},
                     {"cylinder_segments", p.hand_model.cylinder_segments},
                     {"sphere_subdivisions", p.hand_model.sphere_subdivisions},
                     {"seed", p.hand_model.seed}};
  j["closing"] = {{"fast_step_rad", p.closing.fast_step_rad}, {"fast_step_m", p.closing.fast_step_m},
                  {"fine_step_rad", p.closing.fine_step_rad}, {"fine_step_m", p.closing.fine_step_m},
                  {"backoff", p.closing.backoff},             {"contact_depth", p.closing.contact_depth}};
  const ClosingObjectOptions& co = p.closing_object;
  j["closing_object"] = {{"sharp_angle", co.sharp_angle},
                         {"feature_spacing", co.feature_spacing},
                         {"distance_bound", co.distance_bound},
                         {"distance", {{"fine_cell", co.distance.fine_cell},
                                       {"fine_band", co.distance.fine_band},
                                       {"coarse_cell", co.distance.coarse_cell},
                                       {"coarse_band", co.distance.coarse_band},
                                       {"max_bytes", co.distance.max_bytes}}}};
  j["medial"] = {{"num_samples", os.medial.num_samples},
                 {"inside_threshold", os.medial.inside_threshold},
                 {"buried_threshold", os.medial.buried_threshold},
                 {"min_radius_factor", os.medial.min_radius_factor},
                 {"grid_cell", os.medial.grid_cell},
                 {"seed", os.seed}};
  // max_radius is not listed: PrepareObject replaces it by the hands' limit (from the robot).
  j["candidates"] = {{"min_object_angle_deg", os.candidates.min_object_angle_deg},
                     {"search_radius", os.candidates.search_radius},
                     {"rho_axis", os.candidates.rho_axis},
                     {"rho_plane", os.candidates.rho_plane},
                     {"axis_directions", os.candidates.axis_directions},
                     {"flipped", os.candidates.flipped},
                     {"spacing", os.candidates.spacing},
                     {"min_neighbors", os.candidates.min_neighbors}};
  const PalmCandidateOptions& pc = os.palm;
  j["palm_candidates"] = {{"enabled", pc.enabled},       {"spacing", pc.spacing},
                          {"min_width", pc.min_width},   {"max_width", pc.max_width},
                          {"flat_radius", pc.flat_radius}, {"flat_angle_deg", pc.flat_angle_deg},
                          {"mu", pc.mu},                 {"directions", pc.directions},
                          {"max_candidates", pc.max_candidates}};
  const PalmPlacementOptions& pp = p.palm;
  j["palm_placement"] = {{"gap", pp.gap},
                         {"patch_depth", pp.patch_depth},
                         {"min_patch", pp.min_patch},
                         {"point_spacing", pp.point_spacing}};
  // Only with --rest, so that the identity of every run without it stays what it was.
  if (spec.rest.enabled()) {
    const RestSpec& r = spec.rest;
    j["rest"] = {{"poses", r.poses},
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
  return j;
}

std::string ParamsSha256(const json& params) { return Sha256Hex(params.dump()); }

uint64_t ObjectSeed(uint64_t run_seed, const std::string& object_name) {
  // FNV-1a over the name's bytes, then mixed with the run seed (core/rng.h's SplitMix64).
  uint64_t h = 0xcbf29ce484222325ull;
  for (const unsigned char c : object_name) h = (h ^ c) * 0x100000001b3ull;
  return Mix64(run_seed ^ Mix64(h));
}

}  // namespace bigrasp::pipeline
