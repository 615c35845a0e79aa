#include "quadlasso/coarsen/coarsen.h"

#include <algorithm>
#include <cfloat>
#include <chrono>
#include <deque>
#include <cmath>
#include <map>
#include <memory>
#include <set>
#include <unordered_map>

#include <fmt/format.h>

#include "quadlasso/coarsen/pull.h"
#include "quadlasso/core/errors.h"
#include "quadlasso/core/quality.h"
#include "quadlasso/smooth/smooth.h"

namespace quadlasso {

namespace {

using Clock = std::chrono::steady_clock;
double since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

std::size_t live_region_count(const QuadMesh& m, const Region& r) {
  std::size_t n = 0;
  for (std::size_t i = 0; i < r.in.size() && i < m.quad_capacity(); ++i)
    n += r.in[i] && !m.is_deleted(Quad(static_cast<std::uint32_t>(i)));
  return n;
}

void region_quality(const QuadMesh& m, const Region& r, double& min_q, double& mean_q) {
  min_q = DBL_MAX;
  double sum = 0;
  std::size_t n = 0;
  for (std::size_t i = 0; i < r.in.size() && i < m.quad_capacity(); ++i) {
    const Quad q(static_cast<std::uint32_t>(i));
    if (!r.in[i] || m.is_deleted(q)) continue;
    const double sj = scaled_jacobian(m, q);
    min_q = std::min(min_q, sj);
    sum += sj;
    ++n;
  }
  if (n == 0) min_q = 0;
  mean_q = n ? sum / static_cast<double>(n) : 0;
}

// Nodes of live region quads may move.
std::vector<std::uint8_t> movable_nodes(const QuadMesh& m, const Region& r) {
  std::vector<std::uint8_t> mv(m.node_capacity(), 0);
  for (std::size_t i = 0; i < r.in.size() && i < m.quad_capacity(); ++i) {
    const Quad q(static_cast<std::uint32_t>(i));
    if (!r.in[i] || m.is_deleted(q)) continue;
    for (int k = 0; k < 4; ++k) mv[m.corner(q, k).idx()] = 1;
  }
  return mv;
}

using Edge = std::pair<std::uint32_t, std::uint32_t>;
Edge edge_key(const std::pair<Node, Node>& e) {
  return {std::min(e.first.idx(), e.second.idx()), std::max(e.first.idx(), e.second.idx())};
}

// One candidate of the selection: a lasso, or a whole lattice of small rings pulled together.
// Its shape is kept in sorted flat arrays (a pass holds up to a hundred thousand candidates):
// per quad the edges through which its lassos enter and leave it, its quads, and its nodes.
struct Candidate {
  std::vector<const LassoPlan*> plans;
  bool has_ops = false;
  std::vector<std::pair<std::uint32_t, Edge>> edges;  //!< (quad, edge), sorted
  std::vector<std::uint32_t> quads;                   //!< the quads of `edges`, sorted, once each
  std::vector<std::uint32_t> nodes;                   //!< corners of those quads, sorted, once each
  std::size_t removed = 0;     //!< what its trial pull removed
  double min_quality = 0;      //!< and the worst quality it left
  double shared = 0;  //!< half the quads it shares with partners it may be pulled with
  std::string origin;
};

void add_shape(const QuadMesh& m, Candidate& c, const RungLasso& l) {
  const std::size_t n = l.quads.size();
  for (std::size_t k = 0; k < n; ++k) {
    const auto in = k == 0 ? (l.closed ? l.rungs.back() : l.first_end) : l.rungs[k - 1];
    const auto out = (!l.closed && k + 1 == n) ? l.last_end : l.rungs[k];
    const std::uint32_t q = l.quads[k].idx();
    c.edges.emplace_back(q, edge_key(in));
    c.edges.emplace_back(q, edge_key(out));
    for (int i = 0; i < 4; ++i) c.nodes.push_back(m.corner(l.quads[k], i).idx());
  }
}

// After the last add_shape: sorts the arrays and derives the quads.
void seal_shape(Candidate& c) {
  std::sort(c.edges.begin(), c.edges.end());
  std::sort(c.nodes.begin(), c.nodes.end());
  c.nodes.erase(std::unique(c.nodes.begin(), c.nodes.end()), c.nodes.end());
  c.nodes.shrink_to_fit();
  c.quads.clear();
  for (const auto& qe : c.edges)
    if (c.quads.empty() || c.quads.back() != qe.first) c.quads.push_back(qe.first);
  c.quads.shrink_to_fit();
  c.edges.shrink_to_fit();
}

bool has_quad(const Candidate& c, std::uint32_t q) { return std::binary_search(c.quads.begin(), c.quads.end(), q); }

// Section 4.3: lassos pulled in one pass must not run side by side (no quad of one shares an edge
// with a quad of the other), and where they share quads they must cross, or meet at a corner quad
// they turn in from opposite sides: in each shared quad all their edges are different. Lassos with
// corner operations share no quad (the operations would change the shared quads).
bool compatible(const QuadMesh& m, const Candidate& first, const Candidate& second, std::size_t& shared) {
  shared = 0;
  // Both conditions are symmetric in the two candidates: the smaller one is walked, and looked up
  // in the larger one's sorted arrays.
  const bool swap = second.quads.size() < first.quads.size();
  const Candidate& a = swap ? second : first;
  const Candidate& b = swap ? first : second;
  const auto& ea = a.edges;
  const auto& eb = b.edges;
  for (std::size_t i = 0; i < ea.size();) {
    const std::uint32_t q = ea[i].first;
    std::size_t i2 = i;
    while (i2 < ea.size() && ea[i2].first == q) ++i2;
    auto kb = std::lower_bound(eb.begin(), eb.end(), q, [](const auto& qe, std::uint32_t v) { return qe.first < v; });
    if (kb == eb.end() || kb->first != q) {
      i = i2;
      continue;
    }
    if (a.has_ops || b.has_ops) return false;
    const std::size_t k = static_cast<std::size_t>(kb - eb.begin());
    std::size_t k2 = k;
    while (k2 < eb.size() && eb[k2].first == q) ++k2;
    // All edges different: no edge twice within either list (sorted: side by side) nor in both.
    for (std::size_t x = i + 1; x < i2; ++x)
      if (ea[x].second == ea[x - 1].second) return false;
    for (std::size_t y = k + 1; y < k2; ++y)
      if (eb[y].second == eb[y - 1].second) return false;
    for (std::size_t x = i, y = k; x < i2 && y < k2;) {
      if (ea[x].second == eb[y].second) return false;
      if (ea[x].second < eb[y].second) ++x;
      else ++y;
    }
    ++shared;
    i = i2;
  }
  // Side by side: a quad of one only and a quad of the other only sharing an edge.
  for (std::uint32_t q : a.quads) {
    if (has_quad(b, q)) continue;
    for (int e = 0; e < 4; ++e) {
      const HalfEdge t = m.twin(half_edge(Quad(q), e));
      if (!t.is_valid()) continue;
      const std::uint32_t r = quad_of(t).idx();
      if (has_quad(b, r) && !has_quad(a, r)) return false;
    }
  }
  return true;
}

std::vector<std::pair<int, int>> conflicts_of(const QuadMesh& m, std::vector<Candidate>& cands) {
  // (node, candidate) for every node of every candidate, sorted: candidates that share a node sit
  // side by side, in increasing order.
  std::vector<std::pair<std::uint32_t, int>> at;
  std::size_t total = 0;
  for (const Candidate& c : cands) total += c.nodes.size();
  at.reserve(total);
  for (std::size_t i = 0; i < cands.size(); ++i)
    for (std::uint32_t v : cands[i].nodes) at.emplace_back(v, static_cast<int>(i));
  std::sort(at.begin(), at.end());
  // The touching pairs (a, b), a < b, in increasing order: the candidates after a's own entry in
  // each of its nodes' runs, each once (stamped), sorted. Each pair is checked as it comes.
  std::vector<std::pair<int, int>> conflicts;
  std::vector<int> stamp(cands.size(), -1), later;
  for (std::size_t a = 0; a < cands.size(); ++a) {
    later.clear();
    for (std::uint32_t v : cands[a].nodes)
      for (auto y = std::upper_bound(at.begin(), at.end(), std::make_pair(v, static_cast<int>(a)));
           y != at.end() && y->first == v; ++y) {
        const std::size_t b = static_cast<std::size_t>(y->second);
        if (stamp[b] == static_cast<int>(a)) continue;
        stamp[b] = static_cast<int>(a);
        later.push_back(static_cast<int>(b));
      }
    std::sort(later.begin(), later.end());
    Candidate& ca = cands[a];
    for (int b : later) {
      Candidate& cb = cands[static_cast<std::size_t>(b)];
      std::size_t shared = 0;
      if (!compatible(m, ca, cb, shared)) {
        conflicts.emplace_back(static_cast<int>(a), b);
        continue;
      }
      ca.shared += 0.5 * static_cast<double>(shared);
      cb.shared += 0.5 * static_cast<double>(shared);
    }
  }
  return conflicts;
}

bool lasso_alive(const QuadMesh& m, const RungLasso& l) {
  for (Quad q : l.quads)
    if (m.is_deleted(q)) return false;
  for (auto [a, b] : l.joins())
    if (m.is_deleted(a) || m.is_deleted(b)) return false;
  return true;
}

}  // namespace

namespace {

// One part of what is being coarsened: its quads (flags per quad index) and what it should lose.
struct Part {
  std::vector<std::uint8_t> in;
  std::size_t goal = 0, tolerance = 0;
};

// Everything one pass needs besides the parts.
struct PassContext {
  Journal& j;
  const CoarsenOptions& opt;
  const Geometry* geometry;
  PlanOptions po;
  std::vector<std::uint8_t> all;  // union of the parts: the quads that may change this pass
};

// One pass over several parts: candidates, projection and selection per part (each with its own
// goal), then every chosen pull, then smoothing. Returns the quads removed.
void run_pass(PassContext& ctx, std::vector<Part>& parts, PassReport& pr) {
  Journal& j = ctx.j;
  QuadMesh& m = j.mesh();
  const CoarsenOptions& opt = ctx.opt;
  const Geometry* geometry = ctx.geometry;
  const PlanOptions& po = ctx.po;
  Region region;
  region.in = ctx.all;
  std::vector<Candidate> cands;
  std::deque<LassoPlan> plans;  // stable addresses
  std::vector<int> chosen;
  const std::vector<std::uint8_t> movable = movable_nodes(m, region);
  PullOptions pull_opt;
  pull_opt.smooth_iterations = opt.smooth_iterations;
  pull_opt.max_valence = opt.max_valence;
  pull_opt.movable = &movable;
  for (Part& part : parts) {
    if (part.goal <= part.tolerance) continue;
    const std::size_t first = cands.size();
    // Candidates.
    auto t = Clock::now();
    CandidateOptions co = opt.candidates;
    if (opt.method == CoarsenMethod::adaptive_chord) co.small_rings = false;
    std::vector<Lasso> lassos = candidate_lassos(m, part.in, co);
    if (opt.method == CoarsenMethod::adaptive_chord)
      lassos.erase(std::remove_if(lassos.begin(), lassos.end(), [](const Lasso& l) { return l.origin != "concentric 0"; }),
                   lassos.end());
    pr.candidates += lassos.size();
    pr.seconds_candidates += since(t);

    // Projection, with corner operations, then each pull tried for real and undone (the journal
    // makes that exact): the selection sees what each pull alone gives. A lasso whose corner
    // operations cost quads is offered without them too, and a lattice of small rings also as a
    // whole (pulled together, its shared corner quads are removed once): the selection chooses.
    t = Clock::now();
    std::map<int, std::vector<const LassoPlan*>> families;
    for (const Lasso& l : lassos) {
      LassoPlan p = plan_lasso(j, l, geometry, po);
      if (!p.projection.legal) continue;
      if (opt.method == CoarsenMethod::adaptive_chord && p.corners_left > 0) continue;
      std::vector<LassoPlan> variants;
      if (!p.ops.empty() && opt.method == CoarsenMethod::lasso) {
        LassoPlan plain;
        plain.lasso = to_rungs(m, l);
        plain.projection = p.projection;
        variants.push_back(std::move(plain));
      }
      variants.push_back(std::move(p));
      for (LassoPlan& v : variants) {
        PullOutcome trial = try_pull(j, v, geometry, pull_opt);
        if (!trial.ok || trial.removed == 0 || trial.min_quality < opt.min_quality) continue;
        v.removed = trial.removed;
        plans.push_back(std::move(v));
        const LassoPlan* pp = &plans.back();
        Candidate c;
        c.plans = {pp};
        c.has_ops = !pp->ops.empty();
        c.origin = pp->lasso.origin;
        add_shape(m, c, pp->lasso);
        seal_shape(c);
        c.removed = trial.removed;
        c.min_quality = trial.min_quality;
        cands.push_back(std::move(c));
        if (pp->lasso.family >= 0 && pp->ops.empty()) families[pp->lasso.family].push_back(pp);
      }
    }
    for (auto& [family, members] : families) {
      if (members.size() < 2) continue;
      PullOutcome trial;
      {
        const std::size_t mark = j.mark();
        trial = pull_lassos(j, members, geometry, pull_opt);
        j.undo_to(mark);
      }
      if (!trial.ok || trial.removed == 0 || trial.min_quality < opt.min_quality) continue;
      Candidate c;
      c.plans = members;
      c.origin = fmt::format("lattice of {} rings", members.size());
      for (const LassoPlan* p : members) add_shape(m, c, p->lasso);
      seal_shape(c);
      c.removed = trial.removed;
      c.min_quality = trial.min_quality;
      cands.push_back(std::move(c));
    }
    pr.feasible += cands.size() - first;
    pr.seconds_projection += since(t);

    // Selection (section 4.3), for this part's goal.
    t = Clock::now();
    std::vector<Candidate> mine(std::make_move_iterator(cands.begin() + static_cast<std::ptrdiff_t>(first)),
                                std::make_move_iterator(cands.end()));
    cands.resize(first);
    SelectionProblem sp;
    sp.goal = part.goal;
    sp.tolerance = part.tolerance;
    sp.min_quality = opt.min_quality;
    sp.conflicts = conflicts_of(m, mine);
    for (const Candidate& c : mine) {
      // Quads shared with possible partners count half: the selection adds counts up.
      const double est = static_cast<double>(c.removed) - c.shared;
      sp.candidates.push_back({static_cast<std::size_t>(std::max(1.0, std::round(est))), c.min_quality});
    }
    const Selection sel = select_lassos(sp, opt.selection);
    pr.bb_nodes += sel.nodes_explored;
    pr.bb_optimal = pr.bb_optimal && sel.optimal;
    pr.bb_components += sel.components;
    pr.chosen += sel.chosen.size();
    if (!sel.chosen.empty())
      pr.projected_min_quality = pr.chosen == sel.chosen.size() ? sel.min_quality : std::min(pr.projected_min_quality, sel.min_quality);
    for (int c : sel.chosen) chosen.push_back(static_cast<int>(first) + c);
    for (Candidate& c : mine) cands.push_back(std::move(c));
    pr.seconds_selection += since(t);
  }
  if (chosen.empty()) return;

  // Pulls: chosen candidates that touch are pulled together, as one stitch.
  auto t = Clock::now();
  std::vector<Node> stitched;
  std::vector<int> parent(cands.size());
  for (std::size_t i = 0; i < parent.size(); ++i) parent[i] = static_cast<int>(i);
  auto root = [&](int x) {
    while (parent[static_cast<std::size_t>(x)] != x) x = parent[static_cast<std::size_t>(x)];
    return x;
  };
  {
    std::unordered_map<std::uint32_t, int> owner;
    for (int idx : chosen)
      for (std::uint32_t v : cands[static_cast<std::size_t>(idx)].nodes) {
        auto [it, fresh] = owner.emplace(v, idx);
        if (!fresh) {
          const int a = root(idx), b = root(it->second);
          if (a != b) parent[static_cast<std::size_t>(std::max(a, b))] = std::min(a, b);
        }
      }
  }
  std::map<int, std::vector<const LassoPlan*>> clusters;
  for (int idx : chosen)
    for (const LassoPlan* p : cands[static_cast<std::size_t>(idx)].plans) clusters[root(idx)].push_back(p);
  auto account = [&](const PullOutcome& out, std::size_t n_lassos) {
    pr.pulled += n_lassos;
    pr.removed += out.removed;
    for (const CornerOp& op : out.ops) {
      if (op.kind == CornerOp::Kind::edge_swap) ++pr.edge_swaps;
      if (op.kind == CornerOp::Kind::face_open) ++pr.face_opens;
      if (op.kind == CornerOp::Kind::template_insertion) ++pr.templates;
    }
    stitched.insert(stitched.end(), out.stitched.begin(), out.stitched.end());
  };
  for (auto& [r, group] : clusters) {
    bool alive = true;
    for (const LassoPlan* p : group) alive = alive && lasso_alive(m, p->lasso);
    // Each lasso was tried alone; pulled together (and after other clusters of this pass) they
    // may leave worse quads than any trial did: a pull whose result falls below min_quality is
    // undone like a refused one.
    if (alive && group.size() > 1) {
      const std::size_t mark = j.mark();
      const PullOutcome out = pull_lassos(j, group, geometry, pull_opt);
      if (out.ok && out.min_quality >= opt.min_quality) {
        pr.group_marks.push_back(mark);
        account(out, group.size());
        continue;
      }
      if (out.ok) j.undo_to(mark);
    }
    // One by one: a single lasso, or a cluster whose joint pull was refused.
    for (const LassoPlan* p : group) {
      if (!lasso_alive(m, p->lasso)) {
        ++pr.refused;
        continue;
      }
      const std::size_t mark = j.mark();
      const PullOutcome out = pull_lasso(j, *p, geometry, pull_opt);
      if (!out.ok || out.min_quality < opt.min_quality) {
        if (out.ok) j.undo_to(mark);
        ++pr.refused;
        continue;
      }
      pr.group_marks.push_back(mark);
      account(out, 1);
    }
  }
  pr.seconds_pull += since(t);

  // Smoothing around everything stitched this pass: two rings of movable nodes.
  t = Clock::now();
  {
    std::set<Node> ring;
    std::vector<Node> frontier;
    for (Node v : stitched)
      if (!m.is_deleted(v) && ring.insert(v).second) frontier.push_back(v);
    std::vector<Node> nb;
    for (int depth = 0; depth < 2; ++depth) {
      std::vector<Node> next_frontier;
      for (Node v : frontier) {
        m.neighbours(v, nb);
        for (Node w : nb)
          if (ring.insert(w).second) next_frontier.push_back(w);
      }
      frontier.swap(next_frontier);
    }
    std::vector<Node> free;
    for (Node v : ring)
      if (!m.is_deleted(v) && (v.idx() >= movable.size() || movable[v.idx()])) free.push_back(v);
    SmoothOptions so;
    so.iterations = opt.smooth_iterations;
    const std::size_t mark = j.mark();
    if (!free.empty()) smooth_nodes(j, free, geometry, so);
    if (j.mark() > mark) pr.group_marks.push_back(mark);
  }
  pr.seconds_smooth += since(t);
}

struct Setup {
  std::unique_ptr<PolylineGeometry> polyline;
  const Geometry* geometry = nullptr;
  PlanOptions po;
};

Setup setup(QuadMesh& m, const CoarsenOptions& opt) {
  Setup s;
  s.geometry = opt.geometry;
  if (!s.geometry) {
    s.polyline = std::make_unique<PolylineGeometry>(m);
    s.geometry = s.polyline.get();
  }
  s.po.min_quality = opt.min_quality;
  s.po.ops = opt.quality_ops;
  if (opt.method == CoarsenMethod::adaptive_chord) s.po.ops.straighten = true;
  return s;
}

}  // namespace

CoarsenReport coarsen(Journal& j, Region region, const CoarsenOptions& opt) {
  const auto t_start = Clock::now();
  QuadMesh& m = j.mesh();
  CoarsenReport rep;
  region.in.resize(m.quad_capacity(), 0);
  rep.region_before = live_region_count(m, region);
  if (rep.region_before == 0) throw SpecError("the region selects no quads");
  rep.goal = opt.goal ? *opt.goal : static_cast<std::size_t>(std::llround(opt.ratio * static_cast<double>(rep.region_before)));
  if (rep.goal == 0) throw SpecError("the goal is zero quads: nothing to do (raise --ratio or --goal)");
  rep.tolerance = opt.tolerance ? *opt.tolerance
                                : std::max<std::size_t>(1, static_cast<std::size_t>(std::llround(opt.tolerance_ratio * static_cast<double>(rep.goal))));
  rep.quads_before = m.n_quads();
  Setup su = setup(m, opt);

  rep.stop_reason = "the goal is met";
  for (int pass = 1; opt.max_passes <= 0 || pass <= opt.max_passes; ++pass) {
    if (rep.removed + rep.tolerance >= rep.goal) break;
    PassReport pr;
    pr.pass = pass;
    pr.journal_mark = j.mark();
    region.in.resize(m.quad_capacity(), 1);  // quads made by operations belong to the region
    region_quality(m, region, pr.min_quality_before, pr.mean_quality_before);
    PassContext ctx{j, opt, su.geometry, su.po, region.in};
    std::vector<Part> parts(1);
    parts[0].in = region.in;
    parts[0].goal = rep.goal - rep.removed;
    parts[0].tolerance = rep.tolerance;
    run_pass(ctx, parts, pr);
    if (pr.chosen == 0) {
      rep.stop_reason = "no feasible lasso is left";
      break;
    }
    region.in.resize(m.quad_capacity(), 1);
    region_quality(m, region, pr.min_quality_after, pr.mean_quality_after);
    rep.removed += pr.removed;
    rep.passes.push_back(pr);
    if (opt.progress) opt.progress(pass, rep.removed, live_region_count(m, region));
    if (pr.removed == 0) {
      rep.stop_reason = "no feasible lasso is left";
      break;
    }
    if (opt.max_passes > 0 && pass == opt.max_passes && rep.removed + rep.tolerance < rep.goal) rep.stop_reason = "--max-passes reached";
  }
  region.in.resize(m.quad_capacity(), 1);
  rep.region_after = live_region_count(m, region);
  rep.quads_after = m.n_quads();
  rep.reached = rep.removed + rep.tolerance >= rep.goal;
  if (rep.reached) rep.stop_reason = "the goal is met";
  if (!rep.reached)
    rep.warnings.push_back(fmt::format("the goal was not met: removed {} of the {} quads asked ({} short; {})", rep.removed,
                                       rep.goal, rep.goal - rep.removed, rep.stop_reason));
  rep.seconds = since(t_start);
  return rep;
}

namespace {

// Own size (square root of the area) and wanted size of every live quad.
struct SizeSample {
  std::vector<double> own, wanted;  // per quad index; 0 for deleted quads
};

SizeSample sample_sizes(const QuadMesh& m, const SizeFieldOptions& field, double& seconds) {
  SizeSample s;
  s.own.assign(m.quad_capacity(), 0.0);
  s.wanted.assign(m.quad_capacity(), 0.0);
  std::vector<Vec3> pts;
  std::vector<std::uint32_t> idx;
  for (std::size_t i = 0; i < m.quad_capacity(); ++i) {
    const Quad q(static_cast<std::uint32_t>(i));
    if (m.is_deleted(q)) continue;
    pts.push_back(m.centroid(q));
    idx.push_back(static_cast<std::uint32_t>(i));
    s.own[i] = std::sqrt(std::abs(m.area(q)));
  }
  const auto t = Clock::now();
  std::vector<double> w;
  field.size(pts, w);
  seconds += since(t);
  if (w.size() != pts.size()) throw SpecError(fmt::format("the size field gave {} values for {} points", w.size(), pts.size()));
  for (std::size_t k = 0; k < idx.size(); ++k) {
    if (!std::isfinite(w[k]) || !(w[k] > 0))
      throw SpecError(fmt::format("the size field is {} at ({:.6g}, {:.6g}, {:.6g}): a wanted size must be finite and positive",
                                  w[k], pts[k].x(), pts[k].y(), pts[k].z()));
    s.wanted[idx[k]] = w[k];
  }
  return s;
}

bool too_fine(const SizeSample& s, std::size_t i, double trigger) { return s.wanted[i] > 0 && s.wanted[i] >= trigger * s.own[i]; }

// Connected parts (sharing a node) of the flagged quads; part id per quad, -1 outside.
std::vector<int> components(const QuadMesh& m, const std::vector<std::uint8_t>& flags, int& count) {
  std::vector<int> part(m.quad_capacity(), -1);
  count = 0;
  std::vector<Quad> fan;
  for (std::size_t i = 0; i < m.quad_capacity(); ++i) {
    if (!flags[i] || part[i] >= 0 || m.is_deleted(Quad(static_cast<std::uint32_t>(i)))) continue;
    std::vector<Quad> todo{Quad(static_cast<std::uint32_t>(i))};
    part[i] = count;
    while (!todo.empty()) {
      const Quad q = todo.back();
      todo.pop_back();
      for (int k = 0; k < 4; ++k) {
        m.quads_around(m.corner(q, k), fan);
        for (Quad f : fan)
          if (flags[f.idx()] && part[f.idx()] < 0) {
            part[f.idx()] = count;
            todo.push_back(f);
          }
      }
    }
    ++count;
  }
  return part;
}

double median(std::vector<double> v) {
  if (v.empty()) return 0;
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2), v.end());
  return v[v.size() / 2];
}

}  // namespace

std::vector<std::uint8_t> too_fine_quads(const QuadMesh& m, const SizeFieldOptions& field) {
  double seconds = 0;
  const SizeSample s = sample_sizes(m, field, seconds);
  std::vector<std::uint8_t> fine(m.quad_capacity(), 0);
  for (std::size_t i = 0; i < m.quad_capacity(); ++i) fine[i] = too_fine(s, i, field.trigger);
  return fine;
}

CoarsenReport coarsen_to_size(Journal& j, const SizeFieldOptions& field, const CoarsenOptions& opt) {
  const auto t_start = Clock::now();
  QuadMesh& m = j.mesh();
  if (!field.size) throw SpecError("no size field");
  if (!(field.trigger >= 1.0)) throw SpecError(fmt::format("the trigger must be at least 1, not {}", field.trigger));
  CoarsenReport rep;
  rep.quads_before = m.n_quads();
  Setup su = setup(m, opt);

  // The parts as they are at the start, for the report.
  SizeSample s0 = sample_sizes(m, field, rep.seconds_size_field);
  std::vector<std::uint8_t> fine(m.quad_capacity(), 0);
  for (std::size_t i = 0; i < m.quad_capacity(); ++i) fine[i] = too_fine(s0, i, field.trigger);
  int n_parts = 0;
  std::vector<int> part_of = components(m, fine, n_parts);
  rep.parts.resize(static_cast<std::size_t>(n_parts));
  std::vector<std::vector<double>> ratios(static_cast<std::size_t>(n_parts));
  for (std::size_t i = 0; i < part_of.size(); ++i) {
    if (part_of[i] < 0) continue;
    PartReport& pr = rep.parts[static_cast<std::size_t>(part_of[i])];
    ++pr.quads_before;
    const double r = s0.own[i] / s0.wanted[i];
    ratios[static_cast<std::size_t>(part_of[i])].push_back(r);
  }
  double total_goal = 0;
  for (std::size_t p = 0; p < rep.parts.size(); ++p) {
    double g = 0;
    for (double r : ratios[p]) g += 1.0 - r * r;
    rep.parts[p].goal = static_cast<std::size_t>(std::llround(g));
    rep.parts[p].median_ratio_before = median(ratios[p]);
    total_goal += g;
  }
  rep.region_before = static_cast<std::size_t>(std::count(fine.begin(), fine.end(), 1));
  rep.goal = static_cast<std::size_t>(std::llround(total_goal));
  rep.tolerance = std::max<std::size_t>(1, static_cast<std::size_t>(std::llround(opt.tolerance_ratio * total_goal)));
  if (rep.region_before == 0) {
    rep.reached = true;
    rep.stop_reason = "no quad is finer than the size field asks";
    rep.warnings.push_back(fmt::format("nothing to coarsen: no quad is {} times finer than the size field asks", field.trigger));
    rep.quads_after = m.n_quads();
    rep.seconds = since(t_start);
    return rep;
  }

  std::vector<std::uint8_t> ever(m.quad_capacity(), 0);  // every quad that was too fine at some pass
  // Later passes coarsen only what the first one could: the quads too fine at the start and the
  // quads made since (new handles are appended). A quad next to a part keeps its handle when a
  // pass moves its nodes; it may then look too fine, but it lies outside the region the run may
  // change, and so do its neighbours.
  const std::vector<std::uint8_t> fine_at_start = fine;
  rep.stop_reason = "every part is within tolerance of its goal";
  bool done = false;
  for (int pass = 1; opt.max_passes <= 0 || pass <= opt.max_passes; ++pass) {
    SizeSample s = pass == 1 ? s0 : sample_sizes(m, field, rep.seconds_size_field);
    fine.assign(m.quad_capacity(), 0);
    for (std::size_t i = 0; i < m.quad_capacity(); ++i)
      fine[i] = (i >= fine_at_start.size() || fine_at_start[i]) && too_fine(s, i, field.trigger);
    int n = 0;
    const std::vector<int> comp = components(m, fine, n);
    std::vector<Part> parts(static_cast<std::size_t>(n));
    std::vector<double> goal(static_cast<std::size_t>(n), 0.0);
    for (std::size_t i = 0; i < comp.size(); ++i) {
      if (comp[i] < 0) continue;
      const double r = s.own[i] / s.wanted[i];
      goal[static_cast<std::size_t>(comp[i])] += 1.0 - r * r;
    }
    bool any = false;
    for (std::size_t p = 0; p < parts.size(); ++p) {
      parts[p].in.assign(m.quad_capacity(), 0);
      parts[p].goal = static_cast<std::size_t>(std::llround(goal[p]));
      parts[p].tolerance = std::max<std::size_t>(1, static_cast<std::size_t>(std::llround(opt.tolerance_ratio * goal[p])));
      any |= parts[p].goal > parts[p].tolerance;
    }
    for (std::size_t i = 0; i < comp.size(); ++i)
      if (comp[i] >= 0) {
        parts[static_cast<std::size_t>(comp[i])].in[i] = 1;
        ever[i] = 1;
      }
    if (!any) {
      done = true;
      break;
    }
    PassReport pr;
    pr.pass = pass;
    pr.journal_mark = j.mark();
    Region region;
    region.in = fine;
    region_quality(m, region, pr.min_quality_before, pr.mean_quality_before);
    PassContext ctx{j, opt, su.geometry, su.po, fine};
    run_pass(ctx, parts, pr);
    region.in.resize(m.quad_capacity(), 1);
    region_quality(m, region, pr.min_quality_after, pr.mean_quality_after);
    rep.removed += pr.removed;
    rep.passes.push_back(pr);
    ever.resize(m.quad_capacity(), 1);
    part_of.resize(m.quad_capacity(), -1);
    if (opt.progress) opt.progress(pass, rep.removed, live_region_count(m, region));
    if (pr.chosen == 0 || pr.removed == 0) {
      rep.stop_reason = "no feasible lasso is left";
      break;
    }
    if (opt.max_passes > 0 && pass == opt.max_passes) rep.stop_reason = "--max-passes reached";
  }
  // The report per part: the quads now covering it (new quads join the part of a neighbour).
  std::vector<Quad> fan;
  for (std::size_t i = 0; i < m.quad_capacity(); ++i) {
    const Quad q(static_cast<std::uint32_t>(i));
    if (m.is_deleted(q) || part_of[i] >= 0) continue;
    if (i < ever.size() && !ever[i]) continue;
    for (int k = 0; k < 4 && part_of[i] < 0; ++k) {
      m.quads_around(m.corner(q, k), fan);
      for (Quad f : fan)
        if (part_of[f.idx()] >= 0) {
          part_of[i] = part_of[f.idx()];
          break;
        }
    }
  }
  SizeSample s1 = sample_sizes(m, field, rep.seconds_size_field);
  std::vector<std::vector<double>> after(rep.parts.size());
  for (std::size_t i = 0; i < m.quad_capacity(); ++i) {
    if (m.is_deleted(Quad(static_cast<std::uint32_t>(i))) || part_of[i] < 0) continue;
    ++rep.parts[static_cast<std::size_t>(part_of[i])].quads_after;
    after[static_cast<std::size_t>(part_of[i])].push_back(s1.own[i] / s1.wanted[i]);
  }
  for (std::size_t p = 0; p < rep.parts.size(); ++p) rep.parts[p].median_ratio_after = median(after[p]);
  Region final_region;
  final_region.in = ever;
  final_region.in.resize(m.quad_capacity(), 1);
  rep.region_after = live_region_count(m, final_region);
  rep.quads_after = m.n_quads();
  rep.reached = done;
  if (!done)
    rep.warnings.push_back(fmt::format("the size field's goal was not met: removed {} of about {} quads ({})", rep.removed,
                                       rep.goal, rep.stop_reason));
  rep.seconds = since(t_start);
  return rep;
}

CoarsenReport coarsen(QuadMesh& m, const Region& region, const CoarsenOptions& options) {
  Journal j(m);
  return coarsen(j, region, options);
}

}  // namespace quadlasso
