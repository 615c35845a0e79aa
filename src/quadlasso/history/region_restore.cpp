#include "quadlasso/history/region_restore.h"

#include <algorithm>
#include <optional>
#include <unordered_set>

#include <fmt/format.h>

#include "quadlasso/core/errors.h"
#include "quadlasso/core/quality.h"
#include "quadlasso/core/validity.h"
#include "quadlasso/history/tag_state.h"
#include "quadlasso/io/msh_reader.h"
#include "quadlasso/io/msh_writer.h"

namespace quadlasso {

namespace {

using detail::document_of;
using detail::TagState;

// A group of the log with where it sits.
struct GroupRef {
  std::size_t pass;  // index in log.passes
  std::size_t index;  // index in the pass's groups
};

// What a group touches, by tag: the nodes it changes and the corners and ends of the quads and
// line elements it changes (before and after); the quads and line elements it changes. Two
// groups that touch something in common cannot be separated: that is a dependency.
struct Touched {
  std::vector<std::size_t> nodes, quads, lines;
};

Touched touched_by(const LogGroup& g) {
  Touched t;
  for (const auto& c : g.nodes) t.nodes.push_back(c.tag);
  for (const auto& c : g.quads) {
    t.quads.push_back(c.tag);
    for (const auto& s : {c.before, c.after})
      if (s) t.nodes.insert(t.nodes.end(), s->nodes.begin(), s->nodes.end());
  }
  for (const auto& c : g.lines) {
    t.lines.push_back(c.tag);
    for (const auto& s : {c.before, c.after})
      if (s) t.nodes.insert(t.nodes.end(), s->nodes.begin(), s->nodes.end());
  }
  return t;
}

// The footprint quads of a group by tag: the quads it changes, then the ones it moves corners of.
std::vector<std::size_t> footprint_tags(const LogGroup& g) {
  std::vector<std::size_t> q;
  for (const auto& c : g.quads) q.push_back(c.tag);
  q.insert(q.end(), g.footprint.begin(), g.footprint.end());
  return q;
}

int state_of(const QLog& log, const MshDocument& doc, const RegionRestoreOptions& o) {
  if (log.version < 2)
    throw LogError(fmt::format("{} is a version {} log: it has no edit groups, so it restores in full or by passes only; a "
                               "region restore needs a version 2 log (coarsen the original again)",
                               o.log_name, log.version));
  const std::string fp = fingerprint(doc);
  const std::optional<int> state = log_state(log, fp);
  if (!state)
    throw LogError(fmt::format("{} does not belong to {}: the log undoes a mesh with fingerprint {}, {} has {}", o.log_name,
                               o.mesh_name, log.undoes.substr(0, 16), o.mesh_name, fp.substr(0, 16)));
  return *state;
}

std::vector<GroupRef> groups_of(const QLog& log, int state) {
  std::vector<GroupRef> refs;
  for (std::size_t p = 0; p < static_cast<std::size_t>(state); ++p)
    for (std::size_t k = 0; k < log.passes[p].groups.size(); ++k) refs.push_back({p, k});
  return refs;
}

const LogGroup& group(const QLog& log, const GroupRef& r) { return log.passes[r.pass].groups[r.index]; }

// Undoes the chosen groups (and every later one that depends on them) and writes the result and
// the rest log. `seed[i]` says whether group i of `refs` meets the region.
RegionRestoreResult finish(const MshDocument& doc, const QLog& log, int state, const std::vector<GroupRef>& refs,
                           const std::vector<std::uint8_t>& seed, const RegionRestoreOptions& o) {
  RegionRestoreResult r;
  r.groups = refs.size();
  r.quads_before = doc.mesh.n_quads();

  // Quad tag -> the groups (ascending) that change it or move its corners.
  std::unordered_map<std::size_t, std::vector<std::size_t>> movers;
  std::vector<Touched> touched(refs.size());
  for (std::size_t i = 0; i < refs.size(); ++i) {
    touched[i] = touched_by(group(log, refs[i]));
    for (std::size_t t : footprint_tags(group(log, refs[i]))) movers[t].push_back(i);
  }
  for (auto& [t, v] : movers) v.erase(std::unique(v.begin(), v.end()), v.end());
  for (std::size_t i = 0; i < refs.size(); ++i) r.in_region += seed[i] != 0;

  std::vector<std::uint8_t> chosen = seed, undo;
  TagState st;
  while (true) {
    // The closure: a group is undone when it is chosen or touches something an undone earlier
    // group touches.
    undo.assign(refs.size(), 0);
    std::unordered_set<std::size_t> nodes, quads, lines;
    auto meets = [](const std::unordered_set<std::size_t>& set, const std::vector<std::size_t>& tags) {
      for (std::size_t t : tags)
        if (set.count(t)) return true;
      return false;
    };
    for (std::size_t i = 0; i < refs.size(); ++i) {
      const Touched& t = touched[i];
      if (!chosen[i] && !meets(nodes, t.nodes) && !meets(quads, t.quads) && !meets(lines, t.lines)) continue;
      undo[i] = 1;
      nodes.insert(t.nodes.begin(), t.nodes.end());
      quads.insert(t.quads.begin(), t.quads.end());
      lines.insert(t.lines.begin(), t.lines.end());
    }
    st = TagState(doc.mesh);
    for (std::size_t i = refs.size(); i-- > 0;) {
      if (!undo[i]) continue;
      const LogGroup& g = group(log, refs[i]);
      st.undo(g, detail::ChangeSite{log.passes[refs[i].pass].number, g.number}, o.log_name, o.mesh_name);
    }
    // Where undone and kept groups both moved corners of a quad, the quad has a shape no mesh had:
    // a kept group later than the first undone one there is undone too when the quad's scaled
    // Jacobian falls below the floor.
    QuadMesh m = st.build(o.log_name);
    for (const auto& [curve, points] : log.frame.curve_points) m.set_curve_points(curve, points);
    m.finalize();
    std::unordered_map<std::size_t, Quad> by_tag;
    by_tag.reserve(m.n_quads());
    for (std::size_t k = 0; k < m.quad_capacity(); ++k) {
      const Quad q(static_cast<std::uint32_t>(k));
      by_tag.emplace(m.tag(q), q);
    }
    bool more = false;
    for (const auto& [tag, groups] : movers) {
      std::size_t first_undone = refs.size();
      for (std::size_t i : groups)
        if (undo[i]) {
          first_undone = i;
          break;
        }
      if (first_undone == refs.size()) continue;
      bool later_kept = false;
      for (std::size_t i : groups) later_kept |= i > first_undone && !undo[i];
      if (!later_kept) continue;
      auto q = by_tag.find(tag);
      if (q == by_tag.end() || scaled_jacobian(m, q->second) >= o.min_quality) continue;
      for (std::size_t i : groups)
        if (i > first_undone && !undo[i] && !chosen[i]) {
          chosen[i] = 1;
          more = true;
        }
    }
    if (!more) break;
  }
  for (std::size_t i = 0; i < refs.size(); ++i) {
    r.undone += undo[i];
    r.for_quality += undo[i] && chosen[i] && !seed[i];
  }

  // The rest log: the groups left, in their passes.
  QLog& rest = r.rest;
  rest.version = QLog::format_version;
  rest.restores = log.restores;
  rest.frame = log.frame;
  {
    std::size_t i = 0, number = 0;
    for (std::size_t p = 0; p < static_cast<std::size_t>(state); ++p) {
      const LogPass& lp = log.passes[p];
      LogPass np = lp;
      np.groups.clear();
      bool lost = false;
      for (std::size_t k = 0; k < lp.groups.size(); ++k, ++i) {
        if (undo[i]) {
          lost = true;
          continue;
        }
        np.groups.push_back(lp.groups[k]);
        np.groups.back().number = ++number;
      }
      if (np.groups.empty()) continue;
      if (lost) {
        long removed = 0;
        for (const LogGroup& g : np.groups)
          for (const auto& c : g.quads) removed += (c.before ? 1 : 0) - (c.after ? 1 : 0);
        np.removed = removed > 0 ? static_cast<std::size_t>(removed) : 0;
      }
      np.number = static_cast<int>(rest.passes.size() + 1);
      rest.passes.push_back(std::move(np));
    }
  }

  // The result, and the rest log's states: replayed backwards from it, each pass's groups undone.
  QuadMesh result = st.build(o.log_name);
  {
    TagState back = st;
    for (std::size_t p = rest.passes.size(); p-- > 0;) {
      rest.passes[p].after = fingerprint(document_of(log.frame, back.build(o.log_name)));
      back.undo(rest.passes[p], o.log_name, o.mesh_name);
      rest.passes[p].before = fingerprint(document_of(log.frame, back.build(o.log_name)));
    }
    const std::string first = rest.passes.empty() ? fingerprint(document_of(log.frame, back.build(o.log_name))) : rest.passes.front().before;
    if (first != log.restores)
      throw LogError(fmt::format("{} is inconsistent: its groups left after the region restore do not lead back to the mesh it restores",
                                 o.log_name));
  }

  MshDocument out = document_of(log.frame, std::move(result));
  // Views: carried onto the restored mesh, with the log's original values for what is back as
  // the original had it; the rest log keeps the originals of what its groups still change.
  {
    detail::TouchedTags still;
    for (const LogPass& p : rest.passes) still.add(p);
    out.raw_sections = doc.raw_sections;
    out.views = doc.views;
    const std::vector<ViewValues> given = detail::original_values(log, doc.views, still, &r.values_given);
    carry_views(doc.mesh, file_order(doc), out, &given);
    rest.views = detail::records_after(log, doc.views, out.views, still);
    detail::leave_made_views(log, doc, out);
  }
  const bool all = rest.passes.empty();
  r.version = o.version != 0 ? o.version : all ? (log.frame.header.version_major == 2 ? 2 : 4) : log.output_format;
  r.text = format_msh(to_msh(out, &r.warnings), MshWriteOptions{r.version});
  r.document = to_document(parse_msh(r.text, "the restored mesh"), o.mesh_name);
  const ValidityReport valid = check_validity(r.document.mesh, r.document.build_problems);
  if (!valid.ok())
    throw LogError(fmt::format("{} does not restore {} by region: the result would not be a valid mesh ({})", o.log_name,
                               o.mesh_name, valid.first_line()));
  r.quads_after = r.document.mesh.n_quads();
  rest.undoes = fingerprint(r.document);
  rest.output_format = r.version;
  // The rest log through its own text, from the file as it reads back, all the way.
  const QLog reread = parse_log(format_log(rest), "the rest log");
  const RestoreResult whole = restore_text(r.document, reread, std::nullopt, 4, o.mesh_name, "the rest log");
  if (whole.fingerprint != log.restores)
    throw Error(ExitCode::internal, "the rest log would not restore the original mesh exactly; nothing written");
  return r;
}

}  // namespace

RegionRestoreResult restore_region(const MshDocument& doc, const QLog& log, const QuadSelector& select,
                                   const RegionRestoreOptions& o) {
  const int state = state_of(log, doc, o);
  const std::vector<GroupRef> refs = groups_of(log, state);

  // The footprint quads of every group as they were before it, replayed backwards from the input;
  // then, for those that were not original then, the original quad of the same tag.
  Footprints fp;
  fp.mesh = doc.mesh;
  fp.first = fp.mesh.quad_capacity();
  TagState st(doc.mesh);
  auto add = [&](std::size_t tag, std::size_t g, bool removed, bool before, bool original) {
    auto it = st.quads.find(tag);
    if (it == st.quads.end()) return;
    const LoggedQuad& q = it->second;
    std::array<Node, 4> c;
    for (std::size_t k = 0; k < 4; ++k) {
      auto n = st.nodes.find(q.nodes[k]);
      if (n == st.nodes.end())
        throw LogError(fmt::format("{} is inconsistent: quad {} uses node {}, which does not exist", o.log_name, tag, q.nodes[k]));
      c[k] = fp.mesh.add_node(n->second.pos, q.nodes[k], n->second.cls);
    }
    if (fp.mesh.surface_info(q.surface).flipped) c = {c[0], c[3], c[2], c[1]};
    fp.mesh.raw_add_quad(c, q.surface, tag);
    fp.group.push_back(static_cast<std::uint32_t>(g));
    fp.removed.push_back(removed);
    fp.before.push_back(before);
    fp.original.push_back(original);
  };
  for (std::size_t i = refs.size(); i-- > 0;) {
    const LogGroup& g = group(log, refs[i]);
    st.undo(g, detail::ChangeSite{log.passes[refs[i].pass].number, g.number}, o.log_name, o.mesh_name);
    for (const auto& c : g.quads) add(c.tag, i, !c.after, true, false);
    for (std::size_t t : g.footprint) add(t, i, false, true, false);
  }
  // A footprint quad is original when its group is the first to touch its tag (the sweep ran
  // backwards: the last entry of a tag is its first group). `st` is now the original mesh.
  {
    std::unordered_set<std::size_t> seen;
    const std::size_t n = fp.group.size();
    for (std::size_t k = n; k-- > 0;)
      fp.original[k] = seen.insert(fp.mesh.tag(Quad(static_cast<std::uint32_t>(fp.first + k)))).second;
    for (std::size_t k = 0; k < n; ++k)
      if (!fp.original[k]) add(fp.mesh.tag(Quad(static_cast<std::uint32_t>(fp.first + k))), fp.group[k], false, false, true);
  }
  const std::vector<std::uint8_t> flags = select(fp);
  std::vector<std::uint8_t> seed(refs.size(), 0);
  for (std::size_t k = 0; k < fp.group.size(); ++k)
    if (fp.first + k < flags.size() && flags[fp.first + k]) seed[fp.group[k]] = 1;
  return finish(doc, log, state, refs, seed, o);
}

RegionRestoreResult restore_region(const MshDocument& doc, const QLog& log, const std::vector<std::uint8_t>& quads,
                                   const RegionRestoreOptions& o) {
  const int state = state_of(log, doc, o);
  const std::vector<GroupRef> refs = groups_of(log, state);
  std::unordered_set<std::size_t> flagged;
  for (std::size_t i = 0; i < quads.size() && i < doc.mesh.quad_capacity(); ++i) {
    const Quad q(static_cast<std::uint32_t>(i));
    if (quads[i] && !doc.mesh.is_deleted(q)) flagged.insert(doc.mesh.tag(q));
  }
  std::vector<std::uint8_t> seed(refs.size(), 0);
  for (std::size_t i = 0; i < refs.size(); ++i)
    for (std::size_t t : footprint_tags(group(log, refs[i])))
      if (flagged.count(t)) seed[i] = 1;
  return finish(doc, log, state, refs, seed, o);
}

}  // namespace quadlasso
