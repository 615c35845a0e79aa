#include "quadlasso/run/report_json.h"

#include <string>

namespace quadlasso {

nlohmann::json coarsen_report_json(const CoarsenReport& r) {
  nlohmann::json j;
  j["quads_before"] = r.quads_before;
  j["quads_after"] = r.quads_after;
  j["region_before"] = r.region_before;
  j["region_after"] = r.region_after;
  j["goal"] = r.goal;
  j["tolerance"] = r.tolerance;
  j["removed"] = r.removed;
  j["reached"] = r.reached;
  // The quality asked, and the lowest relative floor a pull kept (lower where the region was
  // already worse than the quality asked).
  j["min_quality"] = r.min_quality;
  j["lowest_floor"] = r.lowest_floor;
  j["stop_reason"] = r.stop_reason;
  j["seconds"] = r.seconds;
  j["warnings"] = r.warnings;
  nlohmann::json passes = nlohmann::json::array();
  for (const PassReport& p : r.passes) {
    nlohmann::json pj;
    pj["pass"] = p.pass;
    pj["candidates"] = p.candidates;
    pj["feasible"] = p.feasible;
    pj["chosen"] = p.chosen;
    pj["pulled"] = p.pulled;
    pj["refused"] = p.refused;
    pj["repaired"] = p.repaired;
    pj["held_back"] = p.held_back;
    pj["planned"] = p.planned;
    pj["plans_skipped"] = p.plans_skipped;
    pj["chords"] = p.chords;
    pj["straightened"] = p.straightened;
    pj["chords_pulled"] = p.chords_pulled;
    pj["straightened_pulled"] = p.straightened_pulled;
    pj["bands"] = p.bands;
    pj["bands_pulled"] = p.bands_pulled;
    pj["projection"] = {{"removed", p.projected_removed}, {"quality_overestimated", p.quality_overestimated}};
    pj["removed"] = p.removed;
    pj["operations"] = {{"edge_swap", p.edge_swaps}, {"face_open", p.face_opens}, {"template", p.templates}};
    pj["branch_and_bound"] = {{"nodes", p.bb_nodes}, {"optimal", p.bb_optimal}, {"components", p.bb_components}};
    pj["projected_min_quality"] = p.projected_min_quality;
    pj["lowest_floor"] = p.lowest_floor;
    pj["quality_before"] = {{"min", p.min_quality_before}, {"mean", p.mean_quality_before}};
    pj["quality_after"] = {{"min", p.min_quality_after}, {"mean", p.mean_quality_after}};
    pj["seconds"] = {{"candidates", p.seconds_candidates}, {"projection", p.seconds_projection},
                     {"selection", p.seconds_selection}, {"pull", p.seconds_pull}, {"smooth", p.seconds_smooth}};
    passes.push_back(pj);
  }
  j["passes"] = passes;
  // Size-field coarsening: the too-fine region's parts as they were, and what covers them now.
  nlohmann::json parts = nlohmann::json::array();
  for (const PartReport& p : r.parts)
    parts.push_back({{"quads_before", p.quads_before}, {"quads_after", p.quads_after}, {"goal", p.goal},
                     {"median_own_over_wanted_before", p.median_ratio_before},
                     // null when no quad is left covering the part (its area went to a neighbour's quads)
                     {"median_own_over_wanted_after", p.quads_after ? nlohmann::json(p.median_ratio_after) : nlohmann::json()}});
  j["parts"] = parts;
  j["seconds_size_field"] = r.seconds_size_field;
  return j;
}

nlohmann::json quality_json(const QualitySummary& q) {
  nlohmann::json j;
  j["quads"] = q.quads;
  j["nodes"] = q.nodes;
  j["min_scaled_jacobian"] = q.min_scaled_jacobian;
  j["mean_scaled_jacobian"] = q.mean_scaled_jacobian;
  j["inverted"] = q.inverted;
  j["min_shape"] = q.min_shape;
  j["mean_shape"] = q.mean_shape;
  j["max_condition"] = q.max_condition;
  j["min_angle_deg"] = q.min_angle_deg;
  j["max_angle_deg"] = q.max_angle_deg;
  j["max_aspect_ratio"] = q.max_aspect_ratio;
  j["area"] = q.area;
  nlohmann::json val = nlohmann::json::object();
  for (auto& [k, n] : q.valence) val[std::to_string(k)] = n;
  j["valence"] = val;
  j["scaled_jacobian_histogram"] = q.sj_histogram;
  return j;
}

}  // namespace quadlasso
