#include "quadlasso/run/coarsen_run.h"

#include <cmath>
#include <cstdlib>

#include <fmt/format.h>

#include "quadlasso/coarsen/corner_ops.h"
#include "quadlasso/core/errors.h"
#include "quadlasso/core/validity.h"
#include "quadlasso/fields/transfer.h"

namespace quadlasso {

std::string option_name(OptionStyle style, const std::string& name) {
  if (style == OptionStyle::command_line) return "--" + name;
  std::string s = name;
  for (char& c : s)
    if (c == '-') c = '_';
  return s;
}

CheckedRequest check_coarsen_request(const CoarsenRequest& r, OptionStyle style) {
  const auto opt = [style](const char* name) { return option_name(style, name); };
  const auto usage = [](const std::string& message) { return InputError(message, ExitCode::usage); };
  if (r.ratio && r.goal) throw usage(fmt::format("give {} or {}, not both", opt("ratio"), opt("goal")));
  if (r.ratio && !(*r.ratio > 0 && *r.ratio < 1))
    throw usage(fmt::format("{} must be between 0 and 1 (exclusive), not {}", opt("ratio"), *r.ratio));
  if (r.goal && *r.goal <= 0) throw usage(fmt::format("{} must be a positive number of quads, not {}", opt("goal"), *r.goal));
  if (r.tolerance && *r.tolerance < 0) throw usage(fmt::format("{} must not be negative", opt("tolerance")));
  if (!(r.min_quality >= 0 && r.min_quality < 1))
    throw usage(fmt::format("{} must be in [0, 1), not {}", opt("min-quality"), r.min_quality));
  if (r.max_passes < 0) throw usage(fmt::format("{} must not be negative", opt("max-passes")));
  if (r.max_valence < 4) throw usage(fmt::format("{} must be at least 4", opt("max-valence")));
  if (r.region == r.size_field)
    throw usage(r.size_field ? fmt::format("give {} or {}, not both", opt("region"), opt("size-field"))
                             : fmt::format("give {} SPEC or {} SPEC: what to coarsen", opt("region"), opt("size-field")));
  if (r.size_field && (r.ratio || r.goal || r.tolerance))
    throw usage(fmt::format("{}, {} and {} go with {}: with {} the goals come from the field", opt("ratio"), opt("goal"),
                            opt("tolerance"), opt("region"), opt("size-field")));
  if (!r.size_field && r.trigger) throw usage(fmt::format("{} goes with {}", opt("trigger"), opt("size-field")));
  CheckedRequest c;
  c.by_size = r.size_field;
  c.trigger = r.trigger ? *r.trigger : 1.5;
  if (!(c.trigger >= 1) || !std::isfinite(c.trigger))
    throw usage(fmt::format("{} must be a number of at least 1, not {}", opt("trigger"), c.trigger));
  if (r.threads && *r.threads < 1) throw usage(fmt::format("{} must be at least 1, not {}", opt("threads"), *r.threads));
  if (r.threads) c.threads = static_cast<int>(std::min<long long>(*r.threads, 1 << 16));

  CoarsenOptions& o = c.options;
  o.threads = c.threads;
  if (r.method == "lasso") o.method = CoarsenMethod::lasso;
  else if (r.method == "adaptive-chord") o.method = CoarsenMethod::adaptive_chord;
  else throw usage(fmt::format("unknown {} '{}' (use lasso or adaptive-chord)", opt("method"), r.method));
  o.quality_ops = parse_quality_ops(r.quality_ops);
  if (r.ratio) o.ratio = *r.ratio;
  if (r.goal) o.goal = static_cast<std::size_t>(*r.goal);
  if (r.tolerance) o.tolerance = static_cast<std::size_t>(*r.tolerance);
  o.min_quality = r.min_quality;
  o.max_passes = static_cast<int>(std::min<long long>(r.max_passes, 1 << 30));
  o.max_valence = static_cast<int>(std::min<long long>(r.max_valence, 1 << 30));
  return c;
}

RegionContext region_context(const MshDocument& doc) {
  RegionContext ctx;
  for (const MshPhysicalName& p : doc.header.physical_names)
    if (p.dim == 2) ctx.physical_by_name[p.name] = p.tag;
  for (const MshEntity& e : doc.header.entities)
    if (e.dim == 2)
      for (int p : e.physicals) ctx.physical_surfaces[std::abs(p)].push_back(e.tag);
  return ctx;
}

std::vector<PassMark> pass_marks(const CoarsenReport& report) {
  std::vector<PassMark> marks;
  for (const PassReport& p : report.passes)
    marks.push_back({p.journal_mark, p.removed, p.pulled, p.edge_swaps, p.face_opens, p.templates, p.group_marks});
  return marks;
}

CoarsenRun::CoarsenRun(MshDocument& doc, bool with_log, const std::string& name) : doc_(doc), journal_(doc.mesh) {
  const ValidityReport before = check_validity(doc.mesh, doc.build_problems);
  if (!before.ok()) throw TopologyError(fmt::format("{} is not a valid mesh: {}", name, before.first_line()));
  if (with_log) recorder_.emplace(doc_, journal_);
  if (!doc.views.empty()) {
    before_ = doc.mesh;
    before_order_ = file_order(doc);
  }
}

CoarsenRun::CoarsenRun(MshDocument& doc, const QLog& chain, const std::string& name, const std::string& chain_name)
    : doc_(doc), journal_(doc.mesh) {
  const ValidityReport before = check_validity(doc.mesh, doc.build_problems);
  if (!before.ok()) throw TopologyError(fmt::format("{} is not a valid mesh: {}", name, before.first_line()));
  recorder_.emplace(doc_, journal_, chain, name, chain_name);
  if (!doc.views.empty()) {
    before_ = doc.mesh;
    before_order_ = file_order(doc);
  }
}

const CoarsenReport& CoarsenRun::run(const Region& region, const CoarsenOptions& options) {
  if (ran_) throw Error(ExitCode::internal, "a coarsening run runs once");
  ran_ = true;
  return finish(coarsen(journal_, region, options));
}

const CoarsenReport& CoarsenRun::run(const SizeFieldOptions& field, const CoarsenOptions& options) {
  if (ran_) throw Error(ExitCode::internal, "a coarsening run runs once");
  ran_ = true;
  return finish(coarsen_to_size(journal_, field, options));
}

const CoarsenReport& CoarsenRun::finish(CoarsenReport report) {
  report_ = std::move(report);
  // The result must be valid, always: otherwise nothing is written.
  const ValidityReport after = check_validity(doc_.mesh);
  if (!after.ok()) throw Error(ExitCode::coarsen_failed, fmt::format("coarsening produced an invalid mesh: {}", after.first_line()));
  // The input's views travel with the mesh: kept where it is unchanged, carried over elsewhere.
  if (before_) views_ = carry_views(*before_, before_order_, doc_);
  return report_;
}

QLog CoarsenRun::log(std::string_view written, int version) const {
  if (!recorder_ || !ran_) throw Error(ExitCode::internal, "the coarsening run was not recorded for a log");
  return recorder_->finish(doc_, journal_, pass_marks(report_), written, version);
}

}  // namespace quadlasso
