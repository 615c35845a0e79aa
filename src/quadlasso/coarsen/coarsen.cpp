#include "quadlasso/coarsen/coarsen.h"

#include <algorithm>
#include <atomic>
#include <cfloat>
#include <chrono>
#include <deque>
#include <cmath>
#include <map>
#include <memory>
#include <set>
#include <tuple>
#include <unordered_map>

#include <fmt/format.h>

#include "quadlasso/coarsen/patch.h"
#include "quadlasso/coarsen/projection.h"
#include "quadlasso/coarsen/pull.h"
#include "quadlasso/core/adjacency.h"
#include "quadlasso/core/parallel.h"
#include "quadlasso/core/scratch.h"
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

using Edge = std::pair<std::uint32_t, std::uint32_t>;
Edge edge_key(const std::pair<Node, Node>& e) {
  return {std::min(e.first.idx(), e.second.idx()), std::max(e.first.idx(), e.second.idx())};
}

// One candidate of the selection: a lasso, or a whole lattice of small rings pulled together.
// Its shape is kept in sorted flat arrays (a pass holds up to a hundred thousand candidates):
// per quad the edges through which its lassos enter and leave it, its quads, and its nodes.
struct Candidate {
  //! The pass's lassos it pulls: one (`lasso`, pulled as `op` says: 0 plain, 1 with corner
  //! operations, 2 straightened into a chord; see PatchPull), or a lattice of small rings
  //! (`lattice`, all plain). A pass holds tens of thousands of candidates, nearly all of one
  //! lasso: two small vectors each were 2 allocations and 48 bytes a candidate.
  int lasso = -1;
  std::uint8_t op = 0;
  std::vector<int> lattice;
  std::size_t size() const { return lattice.empty() ? 1 : lattice.size(); }
  int lasso_at(std::size_t k) const { return lattice.empty() ? lasso : lattice[k]; }
  std::uint8_t op_at(std::size_t) const { return lattice.empty() ? op : std::uint8_t{0}; }
  bool has_ops = false;
  bool band = false;  //!< `lattice` is a two-ring-wide lasso: two concentric layers' lassos
  std::vector<std::pair<std::uint32_t, Edge>> edges;  //!< (quad, edge), sorted; freed once the conflicts are found
  std::vector<std::uint32_t> quads;                   //!< the quads of `edges`, sorted, once each
  std::vector<std::uint32_t> nodes;                   //!< corners of those quads, sorted, once each
  std::size_t removed = 0;     //!< what its projection says its pull removes
  double quality = 0;          //!< and the worst quality it leaves
  double floor = 0;            //!< its relative floor (footprint_floor)
  //! What the selection ranks it by: its projected quality raised by what its floor lies below
  //! the quality asked (a lasso that keeps its floor ranks with one that keeps --min-quality), or
  //! just under the quality asked when it is projected below its floor.
  double min_quality = 0;
  double shared = 0;  //!< half the quads it shares with partners it may be pulled with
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

// Candidate `a`'s quads, each with the range of its entries in a.edges, for looking up many
// candidates against it.
struct Stamped {
  const Candidate* c = nullptr;
  StampMap<std::pair<std::uint32_t, std::uint32_t>> range;
  void set(const Candidate& cand) {
    c = &cand;
    range.clear();
    const auto& e = cand.edges;
    for (std::size_t i = 0; i < e.size();) {
      std::size_t i2 = i;
      while (i2 < e.size() && e[i2].first == e[i].first) ++i2;
      range.set(e[i].first, {static_cast<std::uint32_t>(i), static_cast<std::uint32_t>(i2)});
      i = i2;
    }
  }
};

// All edges of one quad different: none twice within either candidate's entries there (sorted:
// a repeat is side by side) nor in both.
bool distinct_edges(const std::vector<std::pair<std::uint32_t, Edge>>& ea, std::size_t i, std::size_t i2,
                    const std::vector<std::pair<std::uint32_t, Edge>>& eb, std::size_t k, std::size_t k2) {
  for (std::size_t x = i + 1; x < i2; ++x)
    if (ea[x].second == ea[x - 1].second) return false;
  for (std::size_t y = k + 1; y < k2; ++y)
    if (eb[y].second == eb[y - 1].second) return false;
  for (std::size_t x = i, y = k; x < i2 && y < k2;) {
    if (ea[x].second == eb[y].second) return false;
    if (ea[x].second < eb[y].second) ++x;
    else ++y;
  }
  return true;
}

// Section 4.3: lassos pulled in one pass must not run side by side (no quad of one shares an edge
// with a quad of the other), and where they share quads they must cross, or meet at a corner quad
// they turn in from opposite sides: in each shared quad all their edges are different. Lassos with
// corner operations share no quad (the operations would change the shared quads). `shared`: the
// quads they share. The relation is symmetric: `b` is walked, `a` looked up.
bool compatible(const QuadMesh& m, const Stamped& a, const Candidate& b, std::size_t& shared) {
  shared = 0;
  const auto& ea = a.c->edges;
  const auto& eb = b.edges;
  for (std::size_t k = 0; k < eb.size();) {
    const std::uint32_t q = eb[k].first;
    std::size_t k2 = k;
    while (k2 < eb.size() && eb[k2].first == q) ++k2;
    if (const auto* ra = a.range.find(q)) {
      if (a.c->has_ops || b.has_ops) return false;
      if (!distinct_edges(ea, ra->first, ra->second, eb, k, k2)) return false;
      ++shared;
    } else {
      // A quad of b only: a quad of a only beside it is side by side.
      for (int e = 0; e < 4; ++e) {
        const HalfEdge t = m.twin(half_edge(Quad(q), e));
        if (!t.is_valid()) continue;
        const std::uint32_t r = quad_of(t).idx();
        if (a.range.contains(r) && !has_quad(b, r)) return false;
      }
    }
    k = k2;
  }
  return true;
}

// A compatible pair of candidates that share quads, and how many: pulled together, those quads
// are removed once.
struct Sharing {
  int a = 0, b = 0;
  std::uint32_t quads = 0;  // (a pass holds hundreds of thousands of pairs: 12 bytes each)
};

std::vector<std::pair<int, int>> conflicts_of(const QuadMesh& m, const std::vector<Candidate*>& cands,
                                              std::vector<Sharing>& sharing) {
  // The candidates at each node, in compressed rows (each row increasing): candidates that touch
  // share a node.
  thread_local StampMap<std::uint32_t> row_of;
  row_of.clear();
  std::vector<std::uint32_t> count;
  for (const Candidate* c : cands)
    for (std::uint32_t v : c->nodes) {
      bool fresh = false;
      std::uint32_t& r = row_of.get(v, 0, &fresh);
      if (fresh) {
        r = static_cast<std::uint32_t>(count.size());
        count.push_back(0);
      }
      ++count[r];
    }
  std::vector<std::uint32_t> start(count.size() + 1, 0);
  for (std::size_t r = 0; r < count.size(); ++r) start[r + 1] = start[r] + count[r];
  std::vector<int> at(start.back());
  std::vector<std::uint32_t> fill(start.begin(), start.end() - 1);
  for (std::size_t i = 0; i < cands.size(); ++i)
    for (std::uint32_t v : cands[i]->nodes) at[fill[row_of.get(v, 0)]++] = static_cast<int>(i);
  // The touching pairs, each checked once from the larger candidate of the two (compatibility is
  // symmetric, and costs the size of the one walked: a lattice of thousands of rings touches
  // every small ring near it), then sorted (a, b), a < b.
  auto bigger = [&](std::size_t a, std::size_t b) {
    const std::size_t sa_n = cands[a]->edges.size(), sb_n = cands[b]->edges.size();
    return sa_n != sb_n ? sa_n > sb_n : a < b;
  };
  std::vector<std::pair<int, int>> conflicts;
  std::vector<int> stamp(cands.size(), -1), touching;
  thread_local Stamped sa;
  for (std::size_t a = 0; a < cands.size(); ++a) {
    touching.clear();
    for (std::uint32_t v : cands[a]->nodes) {
      const std::uint32_t r = row_of.get(v, 0);
      for (std::uint32_t y = start[r]; y < start[r + 1]; ++y) {
        const std::size_t b = static_cast<std::size_t>(at[y]);
        if (b == a || stamp[b] == static_cast<int>(a) || !bigger(a, b)) continue;
        stamp[b] = static_cast<int>(a);
        touching.push_back(static_cast<int>(b));
      }
    }
    if (touching.empty()) continue;
    std::sort(touching.begin(), touching.end());
    Candidate& ca = *cands[a];
    sa.set(ca);
    for (int b : touching) {
      Candidate& cb = *cands[static_cast<std::size_t>(b)];
      std::size_t shared = 0;
      if (!compatible(m, sa, cb, shared)) {
        conflicts.emplace_back(std::min(static_cast<int>(a), b), std::max(static_cast<int>(a), b));
        continue;
      }
      if (shared > 0)
        sharing.push_back({std::min(static_cast<int>(a), b), std::max(static_cast<int>(a), b), static_cast<std::uint32_t>(shared)});
      // Halves of whole numbers: exact, whatever the order they are added in.
      ca.shared += 0.5 * static_cast<double>(shared);
      cb.shared += 0.5 * static_cast<double>(shared);
    }
  }
  std::sort(conflicts.begin(), conflicts.end());
  std::sort(sharing.begin(), sharing.end(), [](const Sharing& x, const Sharing& y) { return std::tie(x.a, x.b) < std::tie(y.a, y.b); });
  conflicts.shrink_to_fit();  // kept through the selection and the repair rounds
  sharing.shrink_to_fit();
  return conflicts;
}

// What a set of candidates is projected to remove when pulled together: each one's count, less
// the quads chosen partners share (removed once).
std::size_t projected_total(const std::vector<Candidate*>& cands, const std::vector<Sharing>& sharing,
                            const std::vector<std::uint8_t>& in) {
  std::size_t total = 0, shared = 0;
  for (std::size_t i = 0; i < cands.size(); ++i)
    if (in[i]) total += cands[i]->removed;
  for (const Sharing& s : sharing)
    if (in[static_cast<std::size_t>(s.a)] && in[static_cast<std::size_t>(s.b)]) shared += s.quads;
  return total > shared ? total - shared : 0;
}

// Whether keep_window has anything to do: the set's exact total misses the window.
bool window_missed(const std::vector<Candidate*>& cands, const std::vector<Sharing>& sharing, const SelectionProblem& sp,
                   const Selection& sel) {
  if (sel.chosen.empty()) return false;
  const std::size_t lo = sp.goal > sp.tolerance ? sp.goal - sp.tolerance : 0, hi = sp.goal + sp.tolerance;
  std::vector<std::uint8_t> in(cands.size(), 0);
  for (int c : sel.chosen) in[static_cast<std::size_t>(c)] = 1;
  const std::size_t total = projected_total(cands, sharing, in);
  return total < lo || total > hi;
}

// The same problem with every candidate counted whole (keep_window's second selection).
// (SelectionOptions::counts: the problem and its conflicts are not copied.)
std::vector<std::size_t> whole_counts(const std::vector<Candidate*>& cands) {
  std::vector<std::size_t> counts(cands.size());
  for (std::size_t i = 0; i < cands.size(); ++i) counts[i] = cands[i]->removed;
  return counts;
}

// Rounds of keep_window's local search at most (each tries every move once; on the bench plates
// the total stops rising after 3 to 5).
constexpr int kExactRounds = 8;

// Brings a chosen set's exact projected total into [goal - tol, goal + tol] when the selection's
// additive counts (shared quads counted half with every possible partner) put it outside: first
// the same problem with every candidate counted whole (a set of those never removes more than it
// counts), then, from the better of the two, candidates dropped while over and added while under
// (each step the one that lands nearest the goal; ties: the better rank, then the lower index),
// and where that still leaves it short, a local search on the exact total towards the goal.
// `whole`, when given, is that second selection made beforehand (on a core that was idle).
void keep_window(const std::vector<Candidate*>& cands, const std::vector<Sharing>& sharing, const SelectionProblem& sp,
                 const SelectionOptions& so, Selection& sel, const Selection* whole_made = nullptr) {
  if (!window_missed(cands, sharing, sp, sel)) return;
  const std::size_t n = cands.size();
  const std::size_t lo = sp.goal > sp.tolerance ? sp.goal - sp.tolerance : 0, hi = sp.goal + sp.tolerance;
  auto mask_of = [&](const Selection& s) {
    std::vector<std::uint8_t> in(n, 0);
    for (int c : s.chosen) in[static_cast<std::size_t>(c)] = 1;
    return in;
  };
  auto miss = [&](std::size_t t) { return t < lo ? lo - t : t > hi ? t - hi : 0; };
  std::vector<std::uint8_t> in = mask_of(sel);
  std::size_t total = projected_total(cands, sharing, in);
  Selection whole;
  if (whole_made != nullptr) {
    whole = *whole_made;
  } else {
    const std::vector<std::size_t> counts = whole_counts(cands);
    SelectionOptions whole_so = so;
    whole_so.counts = &counts;
    whole = select_lassos(sp, whole_so);
  }
  std::vector<std::uint8_t> in2 = mask_of(whole);
  const std::size_t total2 = projected_total(cands, sharing, in2);
  if (miss(total2) < miss(total) || (miss(total2) == miss(total) && total2 <= hi && total > hi)) {
    sel.nodes_explored += whole.nodes_explored;
    sel.optimal = sel.optimal && whole.optimal;
    in = std::move(in2);
    total = total2;
  }
  // Drops and additions with every count kept up to date (each step looks at every candidate
  // once: the set's total after flipping one is its total, that one's count, and the quads it
  // shares with the set).
  std::vector<std::vector<int>> adj(n);
  std::vector<std::uint8_t> self_conflict(n, 0);
  for (auto [a, b] : sp.conflicts) {
    if (a == b) {
      self_conflict[static_cast<std::size_t>(a)] = 1;
      continue;
    }
    adj[static_cast<std::size_t>(a)].push_back(b);
    adj[static_cast<std::size_t>(b)].push_back(a);
  }
  std::vector<std::vector<std::pair<int, std::size_t>>> shares(n);
  for (const Sharing& sh : sharing) {
    shares[static_cast<std::size_t>(sh.a)].emplace_back(sh.b, sh.quads);
    shares[static_cast<std::size_t>(sh.b)].emplace_back(sh.a, sh.quads);
  }
  std::vector<long long> shared_in(n, 0);  // quads shared with members of the set
  std::vector<int> blocked(n, 0);          // members in conflict with it
  long long raw = 0;
  for (std::size_t i = 0; i < n; ++i)
    if (in[i]) {
      raw += static_cast<long long>(cands[i]->removed);
      for (auto [j, q] : shares[i]) {
        shared_in[static_cast<std::size_t>(j)] += static_cast<long long>(q);
        if (in[static_cast<std::size_t>(j)] && static_cast<std::size_t>(j) > i) raw -= static_cast<long long>(q);
      }
      for (int j : adj[i]) ++blocked[static_cast<std::size_t>(j)];
    }
  auto clamp = [](long long v) { return v > 0 ? static_cast<std::size_t>(v) : std::size_t{0}; };
  total = clamp(raw);
  auto dist = [&](std::size_t t) { return t > sp.goal ? t - sp.goal : sp.goal - t; };
  for (int step = 0; step < static_cast<int>(2 * n) && miss(total) > 0; ++step) {
    int best = -1;
    std::size_t best_total = 0;
    long long best_raw = 0;
    for (std::size_t i = 0; i < n; ++i) {
      if (total > hi ? !in[i] : in[i]) continue;
      if (!in[i]) {
        if (cands[i]->min_quality < sp.min_quality) continue;
        if (blocked[i] > 0 || self_conflict[i]) continue;
      }
      const long long d = static_cast<long long>(cands[i]->removed) - shared_in[i];
      const long long r = in[i] ? raw - d : raw + d;
      const std::size_t t = clamp(r);
      if (total < lo && t > hi) continue;  // adding must not jump over the window
      if (best < 0 || dist(t) < dist(best_total) ||
          (dist(t) == dist(best_total) && cands[i]->min_quality > cands[static_cast<std::size_t>(best)]->min_quality)) {
        best = static_cast<int>(i);
        best_total = t;
        best_raw = r;
      }
    }
    if (best < 0) break;
    const std::size_t k = static_cast<std::size_t>(best);
    const long long sign = in[k] ? -1 : 1;
    in[k] ^= 1;
    for (auto [j, q] : shares[k]) shared_in[static_cast<std::size_t>(j)] += sign * static_cast<long long>(q);
    for (int j : adj[k]) blocked[static_cast<std::size_t>(j)] += static_cast<int>(sign);
    raw = best_raw;
    total = best_total;
  }
  // Still short of the window after a search its budget cut short (a large part: on the bench
  // plates' pass 1, 38,000 candidates in one part): a local search on the exact total, up to the
  // goal (the pass cannot reach it otherwise, and every quad it removes now is a quad a later
  // pass need not). A search that finished has found the best set by its counts. Moves, in
  // candidate order, each kept only when the total rises and stays within goal + tolerance:
  // - fill: a candidate nothing in the set conflicts with goes in;
  // - swap: a member goes out, and the candidates only it kept out go in (the largest gain first);
  // - insertion: a candidate one or two members keep out goes in, they go out, and the candidates
  //   their leaving frees go in (the largest gain first).
  // Gains are exact (quads shared with members are removed once). Only candidates projected to
  // keep their floor take part: the greedy steps above let uncertain ones in where they must, and
  // the sets the search makes are large stitches (crossing rings), where one pull below its floor
  // refuses its whole group. On the 163k-quad bench plate pass 1 rises from 49,805 to 54,275 quads
  // projected and reaches the run's window in one pass.
  if (total < lo && !sel.optimal) {
    auto certain = [&](std::size_t i) { return cands[i]->quality >= cands[i]->floor - kFloorSlack && !self_conflict[i]; };
    auto gain = [&](std::size_t i) { return static_cast<long long>(cands[i]->removed) - shared_in[i]; };
    std::vector<std::pair<std::size_t, bool>> log;  // flips made by a move: (candidate, went in)
    auto flip = [&](std::size_t i, bool add) {
      const long long sign = add ? 1 : -1;
      raw += sign * gain(i);  // (what it shares with members does not change by its own flip)
      in[i] = add ? 1 : 0;
      for (auto [k, q] : shares[i]) shared_in[static_cast<std::size_t>(k)] += sign * static_cast<long long>(q);
      for (int k : adj[i]) blocked[static_cast<std::size_t>(k)] += static_cast<int>(sign);
      log.emplace_back(i, add);
    };
    auto undo = [&](long long raw_before) {
      for (auto it = log.rbegin(); it != log.rend(); ++it) {
        const auto [i, added] = *it;
        const long long sign = added ? -1 : 1;
        in[i] = added ? 0 : 1;
        for (auto [k, q] : shares[i]) shared_in[static_cast<std::size_t>(k)] += sign * static_cast<long long>(q);
        for (int k : adj[i]) blocked[static_cast<std::size_t>(k)] += static_cast<int>(sign);
      }
      raw = raw_before;
    };
    // Greedy over `pool`: while a free candidate of it gains quads, the largest gain goes in.
    auto refill = [&](const std::vector<int>& pool) {
      for (;;) {
        std::size_t best = n;
        long long best_gain = 0;
        for (int x : pool) {
          const std::size_t xi = static_cast<std::size_t>(x);
          if (in[xi] || blocked[xi] > 0 || !certain(xi)) continue;
          const long long g = gain(xi);
          if (g > best_gain) {
            best = xi;
            best_gain = g;
          }
        }
        if (best == n) return;
        flip(best, true);
      }
    };
    // A move kept when the total rises and stays in the window's top, else undone.
    auto settle = [&](long long raw_before) {
      if (raw > raw_before && clamp(raw) <= hi) {
        total = clamp(raw);
        return true;
      }
      undo(raw_before);
      return false;
    };
    std::vector<int> pool;
    const std::size_t aim = sp.goal;
    for (int round = 0; round < kExactRounds && total < aim; ++round) {
      bool moved = false;
      for (std::size_t i = 0; i < n && total < aim; ++i) {
        if (in[i] || blocked[i] > 0 || !certain(i) || gain(i) <= 0) continue;
        const long long before = raw;
        log.clear();
        flip(i, true);
        moved |= settle(before);
      }
      for (std::size_t v = 0; v < n && total < aim; ++v) {
        if (!in[v]) continue;
        pool.clear();
        for (int w : adj[v])
          if (!in[static_cast<std::size_t>(w)] && blocked[static_cast<std::size_t>(w)] == 1) pool.push_back(w);
        if (pool.empty()) continue;
        const long long before = raw;
        log.clear();
        flip(v, false);
        refill(pool);
        moved |= settle(before);
      }
      for (std::size_t w = 0; w < n && total < aim; ++w) {
        if (in[w] || blocked[w] == 0 || blocked[w] > 2 || !certain(w)) continue;
        const long long before = raw;
        log.clear();
        pool.clear();
        for (int u : adj[w])
          if (in[static_cast<std::size_t>(u)]) {
            flip(static_cast<std::size_t>(u), false);
            pool.insert(pool.end(), adj[static_cast<std::size_t>(u)].begin(), adj[static_cast<std::size_t>(u)].end());
          }
        flip(w, true);
        std::sort(pool.begin(), pool.end());
        pool.erase(std::unique(pool.begin(), pool.end()), pool.end());
        refill(pool);
        moved |= settle(before);
      }
      if (!moved) break;
    }
  }
  sel.chosen.clear();
  sel.min_quality = 0;
  for (std::size_t i = 0; i < n; ++i)
    if (in[i]) {
      sel.min_quality = sel.chosen.empty() ? cands[i]->min_quality : std::min(sel.min_quality, cands[i]->min_quality);
      sel.chosen.push_back(static_cast<int>(i));
    }
  sel.removed = total;
  sel.reaches_goal = miss(total) == 0;
}

}  // namespace

namespace {

// One part of what is being coarsened: its quads and what it should lose.
struct Part {
  std::vector<Quad> quads;  // live, increasing
  std::size_t goal = 0, tolerance = 0;
};

// Everything one pass needs besides the parts.
struct PassContext {
  Journal& j;
  const CoarsenOptions& opt;
  const Geometry* geometry;
  PlanOptions po;
  //! The nodes the run may move, per node index (beyond the end: made by the run, so movable):
  //! those of the quads the run was asked to change. A pass moves only nodes of its parts' quads
  //! that are also in this set, so that quads a corner operation made with a node of the region's
  //! first outer ring do not let a later pass move that node.
  const std::vector<std::uint8_t>* run_nodes = nullptr;
};

// The nodes of the quads marked in `in` (see PassContext::run_nodes).
std::vector<std::uint8_t> nodes_of(const QuadMesh& m, const std::vector<std::uint8_t>& in) {
  std::vector<std::uint8_t> nodes(m.node_capacity(), 0);
  for (std::size_t i = 0; i < in.size() && i < m.quad_capacity(); ++i) {
    const Quad q(static_cast<std::uint32_t>(i));
    if (!in[i] || m.is_deleted(q)) continue;
    for (int k = 0; k < 4; ++k) nodes[m.corner(q, k).idx()] = 1;
  }
  return nodes;
}

int thread_count(const CoarsenOptions& opt) { return opt.threads > 0 ? opt.threads : hardware_threads(); }

// Quads a pass made or changed that are worse than this get their nodes smoothed again at the
// end of the pass (run_pass: polish).
constexpr double kPolishBelow = 0.5;
// Repair rounds of a pass at most (each tries the neighbours of the pulls the last one refused).
constexpr int kRepairRounds = 3;
// Lasso quads the two-ring-wide lassos of a pass may project at least, whatever the region's size.
constexpr double kBandBudgetMin = 4096;

// A lasso of the pass, with what its projection says its pull gives.
struct PassLasso {
  Lasso lasso;
  int part = 0;
  // The plain stitch, projected: the figures the pass reads of its Projection (a pass holds tens
  // of thousands of lassos; the whole Projection, with its refusal text, is twice the size).
  bool plain_legal = false;
  int plain_max_valence = 0;
  double plain_quality = -1;
  bool plain_ok = false;     // offered without corner operations
  bool ops_ok = false;       // offered with corner operations (planned again at pull time)
  std::size_t plain_removed = 0, ops_removed = 0;
  double ops_quality = 0;
  double floor = 0;          // relative floor: the lower of --min-quality and its footprint's worst
  // The adaptive chord method's plan (a dry part's bounding lasso with an operation at every
  // corner, so that it becomes one chord), offered where lassos run dry.
  bool straight_ok = false;
  std::size_t straight_removed = 0;
  double straight_quality = 0;
};

// The quads and nodes the journal records since `mark` changed (by index): what a pass has
// touched so far. Quads whose corners changed, were removed or made; nodes moved, merged or made.
struct Touched {
  StampSet quads, nodes;
};

// Adds what the records from `mark` on touched (a caller that has read up to `mark` before reads
// only what came after).
void touched_since(const Journal& j, std::size_t mark, Touched& t) {
  const auto& recs = j.records();
  for (std::size_t r = mark; r < recs.size(); ++r) {
    const EditRecord& rec = recs[r];
    switch (rec.kind) {
      case EditRecord::Kind::add_quad:
      case EditRecord::Kind::delete_quad:
      case EditRecord::Kind::set_corners:
        t.quads.insert(rec.index);
        break;
      case EditRecord::Kind::add_node:
      case EditRecord::Kind::delete_node:
      case EditRecord::Kind::move_node:
      case EditRecord::Kind::set_class:
        t.nodes.insert(rec.index);
        break;
      default:
        break;
    }
  }
}

// A chosen set of candidates pulled together (they touch), and where it lies.
struct Cluster {
  std::vector<int> candidates;
  PatchPull pull;
  std::vector<Quad> seeds;  // its lassos' quads
  Vec3 lo = Vec3::Constant(DBL_MAX), hi = Vec3::Constant(-DBL_MAX);
  double size = 0;  // mean square root of its quads' areas
  std::size_t projected_removed = 0;
  double projected_quality = 0;  // the worst raw projected quality of its candidates
  bool accepted = false;
  int part = 0;
};

// What the pulls of a pass did, summed.
struct PullTally {
  std::size_t pulled = 0, refused = 0, removed = 0, projected = 0, overestimated = 0;
  std::size_t held_back = 0;  // lassos not pulled: their part would go past goal + tolerance
  //! Per part: quads it may still lose this pass (goal + tolerance less what it lost); a pull
  //! that removes more than that is held back (the real pull removed more than projected).
  std::vector<std::size_t> room;
  std::size_t edge_swaps = 0, face_opens = 0, templates = 0;
  //! Adds what a repair round pulled (its refusals are not the pass's: those lassos were not
  //! chosen by the selection); `o` started from this room, and its room is what is left.
  void add_pulled(const PullTally& o) {
    room = o.room;
    pulled += o.pulled;
    removed += o.removed;
    projected += o.projected;
    overestimated += o.overestimated;
    held_back += o.held_back;
    edge_swaps += o.edge_swaps;
    face_opens += o.face_opens;
    templates += o.templates;
  }
};

// Pulls the clusters through patches: big clusters one at a time, small ones in batches of
// patches that share no quad, worked on in parallel and written in a fixed order (see patch.h).
void pull_clusters(PassContext& ctx, std::vector<Cluster>& clusters, const std::vector<std::uint8_t>& movable,
                   PassReport& pr, PullTally& tally) {
  Journal& j = ctx.j;
  const QuadMesh& m = j.mesh();
  const CoarsenOptions& opt = ctx.opt;
  const int threads = thread_count(opt);
  if (clusters.empty()) return;
  j.build_line_index();
  PatchOptions popt;
  popt.radius = 4;
  popt.plan = ctx.po;
  popt.pull.smooth_iterations = opt.smooth_iterations;
  popt.pull.max_valence = opt.max_valence;
  popt.pull.smooth_rings = 2;
  popt.geometry = ctx.geometry;
  popt.movable = &movable;

  // Where each cluster lies, and the grid of tiles: cells of 32 quad sizes; a cluster wider than
  // 12 quad sizes is big and gets a patch of its own.
  double h_sum = 0;
  std::size_t h_n = 0;
  for (Cluster& c : clusters) {
    double s = 0;
    for (Quad q : c.seeds) {
      for (int k = 0; k < 4; ++k) {
        const Vec3& p = m.position(m.corner(q, k));
        c.lo = c.lo.cwiseMin(p);
        c.hi = c.hi.cwiseMax(p);
      }
      s += std::sqrt(std::abs(m.area(q)));
    }
    c.size = c.seeds.empty() ? 0 : s / static_cast<double>(c.seeds.size());
    h_sum += s;
    h_n += c.seeds.size();
  }
  const double h = h_n ? h_sum / static_cast<double>(h_n) : 1.0;
  const double cell = 32 * h;
  std::vector<int> big;
  // (colour, cell x, y, z, cluster) for the small ones: tiles are runs of one cell.
  std::vector<std::tuple<int, long, long, long, int>> placed;
  for (std::size_t i = 0; i < clusters.size(); ++i) {
    const Cluster& c = clusters[i];
    const Vec3 extent = c.hi - c.lo;
    if (!(extent.maxCoeff() <= 12 * h) || !(h > 0)) {
      big.push_back(static_cast<int>(i));
      continue;
    }
    const Vec3 centre = 0.5 * (c.lo + c.hi);
    const long x = static_cast<long>(std::floor(centre.x() / cell));
    const long y = static_cast<long>(std::floor(centre.y() / cell));
    const long z = static_cast<long>(std::floor(centre.z() / cell));
    const int colour = static_cast<int>((x & 1) | ((y & 1) << 1) | ((z & 1) << 2));
    placed.emplace_back(colour, x, y, z, static_cast<int>(i));
  }
  std::sort(placed.begin(), placed.end());
  // Batches of tiles: each big cluster alone, then the tiles of each colour.
  std::vector<std::vector<std::vector<int>>> batches;
  for (int b : big) batches.push_back({{b}});
  for (std::size_t k = 0; k < placed.size();) {
    std::vector<std::vector<int>> batch;
    const int colour = std::get<0>(placed[k]);
    while (k < placed.size() && std::get<0>(placed[k]) == colour) {
      std::vector<int> tile;
      const auto key = std::make_tuple(std::get<1>(placed[k]), std::get<2>(placed[k]), std::get<3>(placed[k]));
      while (k < placed.size() && std::get<0>(placed[k]) == colour &&
             std::make_tuple(std::get<1>(placed[k]), std::get<2>(placed[k]), std::get<3>(placed[k])) == key) {
        tile.push_back(std::get<4>(placed[k]));
        ++k;
      }
      batch.push_back(std::move(tile));
    }
    batches.push_back(std::move(batch));
  }

  // What an accepted pull of a tile's cluster counts for (written at `mark`, an edit group).
  // `pulled` counts the lassos of each of the tile's clusters pulled so far: a cluster is accepted
  // when all of them are (one pulled in part, where a group's stitch was refused, lets the repair
  // rounds give the neighbours of what it refused their chance; what it pulled is no longer
  // fresh for them).
  auto count_pull = [&](const std::vector<int>& tile, const PatchDelta& d, std::size_t mark, std::vector<std::size_t>& pulled) {
    tally.room[static_cast<std::size_t>(clusters[static_cast<std::size_t>(tile[d.pull])].part)] -= d.removed;
    pr.group_marks.push_back(mark);
    pr.lowest_floor = std::min(pr.lowest_floor, d.floor);
    pulled[d.pull] += d.lassos;
    tally.pulled += d.lassos;
    tally.removed += d.removed;
    tally.edge_swaps += d.edge_swaps;
    tally.face_opens += d.face_opens;
    tally.templates += d.templates;
    const Cluster& c = clusters[static_cast<std::size_t>(tile[d.pull])];
    if (d.lassos == c.pull.lassos.size()) {
      tally.projected += c.projected_removed;
      if (d.min_quality < c.projected_quality - 0.05) ++tally.overestimated;
    }
  };
  auto accept_pulled = [&](const std::vector<int>& tile, const std::vector<std::size_t>& pulled) {
    for (std::size_t i = 0; i < tile.size(); ++i) {
      Cluster& c = clusters[static_cast<std::size_t>(tile[i])];
      c.accepted = pulled[i] > 0 && pulled[i] == c.pull.lassos.size();
    }
  };
  // A pull that would take its part past goal + tolerance (it removed more than projected) is
  // held back, with the rest of its patch (it may build on this one).
  auto room_for = [&](const std::vector<int>& tile, const PatchDelta& d) {
    return d.removed <= tally.room[static_cast<std::size_t>(clusters[static_cast<std::size_t>(tile[d.pull])].part)];
  };
  auto write = [&](const std::vector<int>& tile, const PatchResult& res) {
    PatchMap map;
    tally.refused += res.refused_lassos;
    std::vector<std::size_t> pulled(tile.size(), 0);
    for (const PatchDelta& d : res.deltas) {
      const std::size_t mark = j.mark();
      if (!room_for(tile, d)) {
        for (const PatchDelta& e : res.deltas)
          if (&e >= &d) tally.held_back += e.lassos;
        break;
      }
      if (!apply_patch_delta(j, res, d, map)) {
        // The mesh refused it: the rest of the patch may build on it, so it goes too.
        std::size_t rest = 0;
        for (const PatchDelta& e : res.deltas)
          if (&e >= &d) rest += e.lassos;
        tally.refused += rest;
        break;
      }
      count_pull(tile, d, mark, pulled);
    }
    accept_pulled(tile, pulled);
  };
  // A big cluster is worked on alone: on the mesh itself, without a copy (work_in_place).
  auto in_place = [&](const std::vector<int>& tile, const std::vector<Quad>& quads, const std::vector<PatchPull>& pulls) {
    std::vector<std::size_t> pulled(tile.size(), 0);
    const InPlaceResult res = work_in_place(j, quads, pulls, popt, [&](const PatchDelta& d, std::size_t mark) {
      if (!room_for(tile, d)) return false;
      count_pull(tile, d, mark, pulled);
      return true;
    });
    tally.refused += res.refused_lassos;
    tally.held_back += res.held_back;
    accept_pulled(tile, pulled);
  };
  auto pulls_of = [&](const std::vector<int>& tile, std::vector<Quad>& seeds) {
    std::vector<PatchPull> pulls;
    seeds.clear();
    for (int c : tile) {
      pulls.push_back(clusters[static_cast<std::size_t>(c)].pull);
      seeds.insert(seeds.end(), clusters[static_cast<std::size_t>(c)].seeds.begin(), clusters[static_cast<std::size_t>(c)].seeds.end());
    }
    return pulls;
  };

  std::vector<std::vector<int>> deferred;
  StampSet claimed;
  for (std::size_t b = 0; b < batches.size(); ++b) {
    const auto& batch = batches[b];
    const std::size_t n = batch.size();
    if (b < big.size()) {
      std::vector<Quad> seeds;
      const std::vector<PatchPull> pulls = pulls_of(batch[0], seeds);
      in_place(batch[0], patch_quads(m, seeds, popt.radius), pulls);
      continue;
    }
    std::vector<std::vector<Quad>> quads(n);
    std::vector<std::vector<PatchPull>> pulls(n);
    parallel_for(n, threads, [&](std::size_t t) {
      std::vector<Quad> seeds;
      pulls[t] = pulls_of(batch[t], seeds);
      quads[t] = patch_quads(m, seeds, popt.radius);
    });
    // Patches of one batch must share no quad: one that meets an earlier one waits.
    claimed.clear();
    std::vector<std::size_t> go;
    for (std::size_t t = 0; t < n; ++t) {
      bool free = true;
      for (Quad q : quads[t]) free = free && !claimed.contains(q.idx());
      if (!free) {
        deferred.push_back(batch[t]);
        continue;
      }
      for (Quad q : quads[t]) claimed.insert(q.idx());
      go.push_back(t);
    }
    std::vector<PatchResult> results(go.size());
    parallel_for(go.size(), threads, [&](std::size_t k) { results[k] = work_patch(j, quads[go[k]], pulls[go[k]], popt); });
    for (std::size_t k = 0; k < go.size(); ++k) write(batch[go[k]], results[k]);
  }
  for (const std::vector<int>& tile : deferred) {
    std::vector<Quad> seeds;
    const std::vector<PatchPull> pulls = pulls_of(tile, seeds);
    write(tile, work_patch(j, patch_quads(m, seeds, popt.radius), pulls, popt));
  }
}

// One pass over several parts: candidates, projection and selection per part (each with its own
// goal), then every chosen pull (in patches, on several threads), then a repair round where
// pulls were refused.
void run_pass(PassContext& ctx, std::vector<Part>& parts, PassReport& pr) {
  Journal& j = ctx.j;
  QuadMesh& m = j.mesh();
  const CoarsenOptions& opt = ctx.opt;
  const Geometry* geometry = ctx.geometry;
  const PlanOptions& po = ctx.po;
  const int threads = thread_count(opt);
  const std::size_t pass_mark = j.mark();
  // Each pull keeps its relative floor: the lower of the quality asked and the worst quality its
  // footprint has before it (patch.h), so a lasso never leaves its neighbourhood worse than both.
  const double asked = opt.min_quality;
  // The rank the selection sees for a candidate projected below its floor: just under the quality
  // asked, so that sets of candidates projected above their floors win whenever they reach the goal.
  const double uncertain = asked - 0.05;
  auto rank = [&](double quality, double floor) { return quality < floor - kFloorSlack ? uncertain : quality + (asked - floor); };
  const bool adaptive = opt.method == CoarsenMethod::adaptive_chord;

  // Which part each quad is in (1-based), and the nodes that may move: those of region quads that
  // the run may move.
  std::vector<std::int32_t> label(m.quad_capacity(), 0);
  std::vector<std::uint8_t> movable(m.node_capacity(), 0);
  const std::vector<std::uint8_t>* run_nodes = ctx.run_nodes;
  for (std::size_t p = 0; p < parts.size(); ++p)
    for (Quad q : parts[p].quads) {
      label[q.idx()] = static_cast<std::int32_t>(p + 1);
      for (int k = 0; k < 4; ++k) {
        const std::size_t v = m.corner(q, k).idx();
        if (run_nodes == nullptr || v >= run_nodes->size() || (*run_nodes)[v]) movable[v] = 1;
      }
    }

  // Candidates, part by part (in parallel).
  auto t = Clock::now();
  CandidateOptions co = opt.candidates;
  if (adaptive) co.small_rings = false;
  // Two tasks per part, the concentric lassos and the small rings (they do not depend on each
  // other), joined in that order: the same list as one call makes, and a single part (a frontal
  // plate's pass 1) keeps both threads busy.
  std::vector<std::vector<Lasso>> found(parts.size()), rings(parts.size());
  parallel_for(2 * parts.size(), threads, [&](std::size_t task) {
    const std::size_t p = task / 2;
    const bool ring_task = task % 2 == 1;
    if (parts[p].goal <= parts[p].tolerance || (ring_task && !co.small_rings)) return;
    CandidateOptions half = co;
    (ring_task ? half.concentric : half.small_rings) = false;
    std::vector<Lasso>& into = ring_task ? rings[p] : found[p];
    into = candidate_lassos(m, QuadSet{&parts[p].quads, &label, static_cast<std::int32_t>(p + 1)}, half);
    if (adaptive)
      into.erase(std::remove_if(into.begin(), into.end(), [](const Lasso& l) { return !l.origin.is_border(); }), into.end());
  });
  for (std::size_t p = 0; p < parts.size(); ++p) {
    found[p].insert(found[p].end(), std::make_move_iterator(rings[p].begin()), std::make_move_iterator(rings[p].end()));
    rings[p] = {};
  }
  std::vector<PassLasso> lassos;
  std::size_t n_found = 0;
  for (const auto& f : found) n_found += f.size();
  lassos.reserve(n_found);
  for (std::size_t p = 0; p < parts.size(); ++p)
    for (Lasso& l : found[p]) {
      PassLasso pl;
      pl.lasso = std::move(l);
      pl.part = static_cast<int>(p);
      lassos.push_back(std::move(pl));
    }
  found.clear();
  pr.candidates += lassos.size();
  pr.seconds_candidates += since(t);

  // Projection of every lasso's plain stitch (in parallel: it only reads the mesh). Where it falls
  // short, and operations may help, the corner operations are planned for real (serially: their
  // trials go through the journal), up to a budget of lasso quads a pass.
  t = Clock::now();
  // The quality of every quad a lasso's footprint can meet (those with a node on a part's quad),
  // measured once for the pass: the lassos' footprints overlap many times over.
  std::vector<double> quality(m.quad_capacity(), std::nan(""));  // NaN: not measured
  {
    std::vector<std::uint8_t> near(m.quad_capacity(), 0);
    std::vector<Quad> list, fan;
    for (const Part& part : parts)
      for (Quad q : part.quads)
        for (int k = 0; k < 4; ++k) {
          m.quads_around(m.corner(q, k), fan);
          for (Quad f : fan)
            if (!near[f.idx()]) {
              near[f.idx()] = 1;
              list.push_back(f);
            }
        }
    parallel_for(list.size(), threads, [&](std::size_t i) { quality[list[i].idx()] = scaled_jacobian(m, list[i]); });
  }
  // A stitch that keeps its floor as it stands is certain whatever the relaxed estimate says (the
  // smoothing after the pull never lowers the worst quality around a node): it is ranked at its
  // floor. On the structured channel a column next to one pulled before projected 0.60 relaxed
  // against 1.0 as stitched, and was never chosen.
  // Each lasso's floor and projection (the pass's lassos, and the chords offered later).
  auto project = [&](PassLasso& pl) {
    pl.floor = footprint_floor(m, pl.lasso.quads, asked, &quality);
    ProjectionOptions pjo = po.projection;
    pjo.check_stitch_below = pl.floor - kFloorSlack;
    Projection pj = project_pull(m, pl.lasso.quads, pl.lasso.joins(m), geometry, pjo);
    if (pj.min_quality < pl.floor - kFloorSlack && pj.valence_repairs == 0 && pj.min_quality_as_stitched >= pl.floor)
      pj.min_quality = pl.floor;
    pl.plain_removed = pj.removed > pj.valence_repairs ? pj.removed - pj.valence_repairs : 0;
    // The projection errs on the safe side (its relaxation is cruder than the smoothing, and it
    // measures a node of valence 6 or more before the repair splits it): a stitch projected below
    // the floor is still offered, as uncertain, and the real pull decides.
    pl.plain_ok = !adaptive && pj.legal && pl.plain_removed > 0;
    pl.plain_legal = pj.legal;
    pl.plain_max_valence = pj.max_valence;
    pl.plain_quality = pj.min_quality;
  };
  parallel_for(lassos.size(), threads, [&](std::size_t i) { project(lassos[i]); });
  // (planned in patches, in parallel: a plan tries its operations for real, on its own copy)
  // A plan tries operations at each corner that projects short, re-projecting the lasso each
  // time: its cost grows as the square of the lasso's length, and long lassos are the ones it
  // helps least (on the frontal plates every lasso chosen with operations had at most 17 quads).
  // So the lassos short of their floor are planned shortest first while the squares of their
  // lengths add up to at most plan_budget per region quad (and at least plan_budget_min): a
  // pass's planning costs at most a constant per region quad. The rest are offered plain.
  std::vector<std::size_t> to_plan;
  std::size_t region_quads = 0;
  for (const Part& part : parts) region_quads += part.quads.size();
  for (std::size_t i = 0; i < lassos.size(); ++i) {
    const PassLasso& pl = lassos[i];
    if (!pl.plain_legal || !po.ops.any()) continue;
    const bool short_of =
        pl.plain_quality < pl.floor - kFloorSlack || pl.plain_max_valence >= 6 || po.ops.everywhere || po.ops.straighten;
    if (short_of) to_plan.push_back(i);
  }
  std::stable_sort(to_plan.begin(), to_plan.end(),
                   [&](std::size_t a, std::size_t b) { return lassos[a].lasso.size() < lassos[b].lasso.size(); });
  const double budget = std::max(opt.plan_budget_min, opt.plan_budget * static_cast<double>(region_quads));
  double spent = 0;
  std::size_t kept = 0;
  for (; kept < to_plan.size(); ++kept) {
    const double len = static_cast<double>(lassos[to_plan[kept]].lasso.size());
    if (spent + len * len > budget) break;
    spent += len * len;
  }
  pr.planned += kept;
  pr.plans_skipped += to_plan.size() - kept;
  to_plan.resize(kept);
  std::sort(to_plan.begin(), to_plan.end());
  j.build_line_index();
  // A lasso's plan of corner operations at its floor (every corner straightened: the adaptive
  // chord method).
  auto plan_of = [&](const PassLasso& pl, bool straighten) {
    PlanOptions lpo = po;
    lpo.min_quality = pl.floor;
    lpo.ops.straighten = lpo.ops.straighten || straighten;
    return plan_in_patch(j, pl.lasso, 3, geometry, lpo);
  };
  parallel_for(to_plan.size(), threads, [&](std::size_t k) {
    PassLasso& pl = lassos[to_plan[k]];
    const PatchPlan plan = plan_of(pl, false);
    if (!plan.legal || (adaptive && plan.corners_left > 0)) return;
    if (!plan.has_ops && !adaptive) return;  // nothing helps: the plain stitch is all there is
    pl.ops_removed = plan.removed;
    pl.ops_quality = plan.quality;
    pl.ops_ok = plan.removed > 0;
  });
  // Where the lassos run dry: a part whose lassos projected to keep their floors (plain or with
  // operations) remove less than its goal less its tolerance even all together gets its single
  // chords as well (chords with both ends on the domain boundary, or closed, wholly inside it:
  // section 3's chord collapse, a lasso without corners), offered to the same selection. Only
  // there: a chord coarsens one way only, and where lassos suffice they make the better mesh.
  // The chords offered where lassos run dry: lasso first_chord + i of the pass is chord_lassos[i].
  const std::size_t first_chord = lassos.size();
  std::vector<PassLasso> chord_lassos;
  if (!adaptive) {
    std::vector<double> supply(parts.size(), 0.0);
    for (const PassLasso& pl : lassos) {
      double best = 0;
      if (pl.plain_ok && pl.plain_quality >= pl.floor - kFloorSlack) best = static_cast<double>(pl.plain_removed);
      if (pl.ops_ok && pl.ops_quality >= pl.floor - kFloorSlack) best = std::max(best, static_cast<double>(pl.ops_removed));
      supply[static_cast<std::size_t>(pl.part)] += best;
    }
    std::vector<std::size_t> dry;
    for (std::size_t p = 0; p < parts.size(); ++p)
      if (parts[p].goal > parts[p].tolerance && supply[p] < static_cast<double>(parts[p].goal - parts[p].tolerance)) dry.push_back(p);
    std::vector<std::vector<Lasso>> chords(dry.size());
    parallel_for(dry.size(), threads, [&](std::size_t k) {
      const std::size_t p = dry[k];
      chords[k] = region_chords(m, QuadSet{&parts[p].quads, &label, static_cast<std::int32_t>(p + 1)});
    });
    // A chord that is already one of the part's lassos (a straight border layer) is not offered
    // twice. The chords go into a vector of their own: appending them to the pass's lassos would
    // move every lasso (a frontal plate's pass holds tens of thousands).
    auto key = [](const Lasso& l) {
      std::vector<std::uint32_t> k;
      k.reserve(l.quads.size());
      for (Quad q : l.quads) k.push_back(q.idx());
      std::sort(k.begin(), k.end());
      return k;
    };
    std::vector<int> dry_index(parts.size(), -1);
    for (std::size_t k = 0; k < dry.size(); ++k) dry_index[dry[k]] = static_cast<int>(k);
    std::vector<std::set<std::vector<std::uint32_t>>> known(dry.size());
    for (const PassLasso& pl : lassos) {
      const int k = dry_index[static_cast<std::size_t>(pl.part)];
      if (k >= 0 && !chords[static_cast<std::size_t>(k)].empty()) known[static_cast<std::size_t>(k)].insert(key(pl.lasso));
    }
    for (std::size_t k = 0; k < dry.size(); ++k)
      for (Lasso& l : chords[k]) {
        if (known[k].count(key(l))) continue;
        PassLasso pl;
        pl.lasso = std::move(l);
        pl.part = static_cast<int>(dry[k]);
        chord_lassos.push_back(std::move(pl));
      }
    pr.chords += chord_lassos.size();
    pr.candidates += chord_lassos.size();
    parallel_for(chord_lassos.size(), threads, [&](std::size_t i) { project(chord_lassos[i]); });
    // And the adaptive chord method (section 3): each dry part's bounding lassos (its outer
    // concentric layer) planned with the operation that straightens every corner, offered when
    // no corner is left. Its plan costs the square of the lasso's length, like any plan: lassos
    // longer than the pass's planning budget allows are not planned.
    std::vector<std::size_t> to_straighten;
    for (std::size_t i = 0; i < first_chord; ++i) {
      const PassLasso& pl = lassos[i];
      const double len = static_cast<double>(pl.lasso.size());
      if (dry_index[static_cast<std::size_t>(pl.part)] >= 0 && pl.lasso.origin.is_border() && len * len <= budget)
        to_straighten.push_back(i);
    }
    parallel_for(to_straighten.size(), threads, [&](std::size_t k) {
      PassLasso& pl = lassos[to_straighten[k]];
      const PatchPlan plan = plan_of(pl, true);
      if (!plan.legal || plan.corners_left > 0 || plan.removed == 0) return;
      pl.straight_ok = true;
      pl.straight_removed = plan.removed;
      pl.straight_quality = plan.quality;
    });
    for (std::size_t i : to_straighten) pr.straightened += lassos[i].straight_ok;
  }
  std::vector<double>().swap(quality);  // not needed past the floors; the pulls' peak comes later
  const std::size_t n_lassos = first_chord + chord_lassos.size();
  auto lasso_at = [&](std::size_t i) -> const PassLasso& { return i < first_chord ? lassos[i] : chord_lassos[i - first_chord]; };
  // The candidates of the selection: each lasso plain and with operations where they are offered,
  // and each lattice of small rings as a whole (pulled together, the corner quads its rings share
  // are removed once).
  std::vector<Candidate> cands;
  std::vector<int> cand_part;
  std::map<std::pair<int, int>, std::vector<int>> families;  // (part, family) -> lassos
  std::size_t n_cands = 0;
  for (std::size_t i = 0; i < n_lassos; ++i) {
    const PassLasso& pl = lasso_at(i);
    n_cands += (pl.plain_ok ? 1 : 0) + (pl.ops_ok ? 1 : 0) + (pl.straight_ok ? 1 : 0);
    if (pl.lasso.family >= 0 && pl.plain_ok) families[{pl.part, pl.lasso.family}].push_back(static_cast<int>(i));
  }
  for (const auto& [key, members] : families) n_cands += members.size() >= 2 ? 1 : 0;  // each lattice whole
  // Two-ring-wide lassos (section 4's lassos two quads wide): a concentric layer's lasso and a lasso
  // of the next layer inside it that touches it, pulled as one stitch, offered where either of the
  // two cannot keep its floor alone. The stitch is the outer's pull and then the inner's, whose
  // corners meet the outer's stitched nodes: each corner becomes a block of two by two quads
  // instead of one quad turning, and the quad a single ring's corner leaves flat is not made.
  // (Plain rings that keep their floors alone are left to the selection as they are: pulled
  // side by side they conflict, and one pass pulls every other layer.)
  std::vector<std::pair<int, int>> bands;  // (outer, inner) lassos
  if (!adaptive) {
    std::map<std::pair<int, std::size_t>, std::vector<int>> layer;  // (part, depth) -> lassos
    for (std::size_t i = 0; i < first_chord; ++i) {
      const PassLasso& pl = lassos[i];
      if (pl.lasso.origin.kind == LassoOrigin::Kind::concentric && pl.plain_legal) layer[{pl.part, pl.lasso.origin.at}].push_back(static_cast<int>(i));
    }
    auto alone = [&](const PassLasso& pl) { return pl.plain_ok && pl.plain_quality >= pl.floor - kFloorSlack; };
    std::map<int, std::vector<std::uint32_t>> nodes_of;  // sorted node indices of a layer's lasso
    auto nodes = [&](int i) -> const std::vector<std::uint32_t>& {
      auto [it, fresh] = nodes_of.try_emplace(i);
      if (fresh) {
        for (Quad q : lassos[static_cast<std::size_t>(i)].lasso.quads)
          for (int k = 0; k < 4; ++k) it->second.push_back(m.corner(q, k).idx());
        std::sort(it->second.begin(), it->second.end());
        it->second.erase(std::unique(it->second.begin(), it->second.end()), it->second.end());
      }
      return it->second;
    };
    auto touch = [&](int a, int b) {
      const auto& na = nodes(a);
      const auto& nb = nodes(b);
      for (std::size_t x = 0, y = 0; x < na.size() && y < nb.size();) {
        if (na[x] == nb[y]) return true;
        if (na[x] < nb[y]) ++x;
        else ++y;
      }
      return false;
    };
    for (const auto& [key, outer] : layer) {
      const auto inner = layer.find({key.first, key.second + 1});
      if (inner == layer.end()) continue;
      for (int a : outer)
        for (int b : inner->second)
          if ((!alone(lassos[static_cast<std::size_t>(a)]) || !alone(lassos[static_cast<std::size_t>(b)])) && touch(a, b))
            bands.emplace_back(a, b);
    }
    // Their projections cost their lengths: the shortest are projected first, while the lengths
    // add up to at most a quarter of the region's quads (at least kBandBudgetMin). On a frontal
    // plate the long layers left out (hundreds of quads each) project an inverted quad alone
    // and together nearly always (of the 350 bands the 148k-quad plate's two passes projected, 347
    // fell below 0.3).
    auto len = [&](const std::pair<int, int>& b) {
      return lassos[static_cast<std::size_t>(b.first)].lasso.size() + lassos[static_cast<std::size_t>(b.second)].lasso.size();
    };
    std::stable_sort(bands.begin(), bands.end(), [&](const auto& x, const auto& y) { return len(x) < len(y); });
    const double band_budget = std::max(kBandBudgetMin, 0.25 * static_cast<double>(region_quads));
    double spent_on_bands = 0;
    std::size_t within = 0;
    for (; within < bands.size(); ++within) {
      spent_on_bands += static_cast<double>(len(bands[within]));
      if (spent_on_bands > band_budget) break;
    }
    bands.resize(within);
    std::sort(bands.begin(), bands.end());
  }
  n_cands += bands.size();
  // What it holds at most, and nearly exactly (a lattice whose projection falls short is left
  // out): no doubling. Counting a lattice per two rings, as before, reserved twice what the
  // frontal plates' passes hold (6 MB of the 148k-quad plate's heap).
  cands.reserve(n_cands);
  cand_part.reserve(n_cands);
  for (std::size_t i = 0; i < n_lassos; ++i) {
    const PassLasso& pl = lasso_at(i);
    // with_ops: 0 plain, 1 with corner operations, 2 straightened into a chord (PatchPull).
    for (int with_ops = 0; with_ops < 3; ++with_ops) {
      if (with_ops == 0 ? !pl.plain_ok : with_ops == 1 ? !pl.ops_ok : !pl.straight_ok) continue;
      Candidate c;
      c.lasso = static_cast<int>(i);
      c.op = static_cast<std::uint8_t>(with_ops);
      c.has_ops = with_ops != 0;
      c.removed = with_ops == 0 ? pl.plain_removed : with_ops == 1 ? pl.ops_removed : pl.straight_removed;
      c.quality = with_ops == 0 ? pl.plain_quality : with_ops == 1 ? pl.ops_quality : pl.straight_quality;
      c.floor = pl.floor;
      c.min_quality = rank(c.quality, c.floor);
      cands.push_back(std::move(c));
      cand_part.push_back(pl.part);
    }
  }
  // Lassos offered only as a whole, pulled as one stitch: each lattice of small rings, then each
  // two-ring-wide lasso. Offered when the whole is projected to keep its floor (the lowest of its
  // lassos'): a whole is no gamble.
  struct Together {
    std::vector<int> lassos;
    int part = 0;
    bool band = false;
  };
  std::vector<Together> together;
  for (auto& [key, members] : families)
    if (members.size() >= 2) together.push_back({members, key.first, false});
  for (const auto& [outer, inner] : bands) together.push_back({{outer, inner}, lassos[static_cast<std::size_t>(outer)].part, true});
  std::vector<Projection> together_proj(together.size());
  parallel_for(together.size(), threads, [&](std::size_t w) {
    std::vector<Quad> quads;
    std::vector<std::pair<Node, Node>> joins;
    for (int i : together[w].lassos) {
      const Lasso& l = lasso_at(static_cast<std::size_t>(i)).lasso;
      quads.insert(quads.end(), l.quads.begin(), l.quads.end());
      const auto js = l.joins(m);
      joins.insert(joins.end(), js.begin(), js.end());
    }
    together_proj[w] = project_pull(m, quads, joins, geometry, po.projection);
  });
  for (std::size_t w = 0; w < together.size(); ++w) {
    const Projection& pj = together_proj[w];
    const std::size_t removed = pj.removed > pj.valence_repairs ? pj.removed - pj.valence_repairs : 0;
    double floor = asked;
    for (int i : together[w].lassos) floor = std::min(floor, lasso_at(static_cast<std::size_t>(i)).floor);
    if (!pj.legal || removed == 0 || pj.min_quality < floor - kFloorSlack) continue;
    Candidate c;
    c.lattice = std::move(together[w].lassos);
    c.band = together[w].band;
    c.removed = removed;
    c.quality = pj.min_quality;
    c.floor = floor;
    c.min_quality = rank(c.quality, c.floor);
    cands.push_back(std::move(c));
    cand_part.push_back(together[w].part);
    pr.bands += together[w].band ? 1 : 0;
  }
  std::vector<Projection>().swap(together_proj);
  parallel_for(cands.size(), threads, [&](std::size_t i) {
    for (std::size_t k = 0; k < cands[i].size(); ++k)
      add_shape(m, cands[i], to_rungs(m, lasso_at(static_cast<std::size_t>(cands[i].lasso_at(k))).lasso));
    seal_shape(cands[i]);
  });
  pr.feasible += cands.size();
  pr.seconds_projection += since(t);

  // Selection (section 4.3), part by part (in parallel), for each part's goal.
  t = Clock::now();
  std::vector<std::vector<int>> of_part(parts.size());
  for (std::size_t i = 0; i < cands.size(); ++i) of_part[static_cast<std::size_t>(cand_part[i])].push_back(static_cast<int>(i));
  std::vector<Selection> sels(parts.size());
  std::vector<std::vector<Candidate*>> part_cands(parts.size());
  std::vector<std::vector<Sharing>> part_sharing(parts.size());
  std::vector<SelectionProblem> problems(parts.size());
  // A part too large for the others to keep the remaining cores busy beside it (a frontal plate's
  // pass 1 is one large part and a few small ones) gets the second selection keep_window may
  // need, with every quad counted whole, as a task of its own beside its first (below); the two
  // share one conflict graph (8 MB of the 148k-quad plate's heap at its peak).
  const std::size_t workers = static_cast<std::size_t>(std::max(1, threads));
  std::vector<std::uint8_t> beside(parts.size(), 0);
  for (std::size_t p = 0; p < parts.size(); ++p)
    beside[p] = !of_part[p].empty() && workers > 1 && of_part[p].size() * workers >= cands.size() ? 1 : 0;
  std::vector<std::shared_ptr<const Adjacency>> graphs(parts.size());
  parallel_for(parts.size(), threads, [&](std::size_t p) {
    if (of_part[p].empty()) return;
    std::vector<Candidate*>& mine = part_cands[p];
    for (int i : of_part[p]) mine.push_back(&cands[static_cast<std::size_t>(i)]);
    SelectionProblem& sp = problems[p];
    sp.goal = parts[p].goal;
    sp.tolerance = parts[p].tolerance;
    sp.min_quality = uncertain;
    sp.conflicts = conflicts_of(m, mine, part_sharing[p]);
    for (const Candidate* c : mine) {
      // Quads shared with possible partners count half: the selection adds counts up.
      const double est = static_cast<double>(c->removed) - c->shared;
      sp.candidates.push_back({static_cast<std::size_t>(std::max(1.0, std::round(est))), c->min_quality});
    }
    // The edges were for the conflicts only: what is left of the pass (clusters, repair rounds)
    // reads the quads and nodes. About 4 MB of a 148k-quad plate's heap at the pulls' peak.
    for (Candidate* c : mine) std::vector<std::pair<std::uint32_t, Edge>>().swap(c->edges);
    if (beside[p]) graphs[p] = conflict_graph(sp);
  });
  // Each part's selection is a task, the largest first; a part `beside` marks gets its second
  // selection as a task after the others, made beside its first; when the first turns out not to
  // need it, it is stopped and thrown away. Either way keep_window gets the same sets: the bytes
  // do not depend on the threads.
  std::vector<std::size_t> busy;
  for (std::size_t p = 0; p < parts.size(); ++p)
    if (!of_part[p].empty()) busy.push_back(p);
  std::stable_sort(busy.begin(), busy.end(), [&](std::size_t a, std::size_t b) { return of_part[a].size() > of_part[b].size(); });
  std::vector<std::pair<std::size_t, bool>> tasks;  // (part, the selection with whole counts)
  for (const std::size_t p : busy) tasks.emplace_back(p, false);
  for (const std::size_t p : busy)
    if (beside[p]) tasks.emplace_back(p, true);
  std::vector<Selection> wholes(parts.size());
  std::vector<std::atomic<bool>> not_needed(parts.size());
  for (auto& f : not_needed) f.store(false);
  parallel_for(tasks.size(), threads, [&](std::size_t k) {
    const auto [p, whole] = tasks[k];
    if (whole) {
      if (not_needed[p].load()) return;
      SelectionOptions so = opt.selection;
      so.cancel = &not_needed[p];
      const std::vector<std::size_t> counts = whole_counts(part_cands[p]);
      so.counts = &counts;
      so.graph = graphs[p];
      wholes[p] = select_lassos(problems[p], so);
      return;
    }
    SelectionOptions so = opt.selection;
    so.graph = graphs[p];
    sels[p] = select_lassos(problems[p], so);
    if (beside[p] && !window_missed(part_cands[p], part_sharing[p], problems[p], sels[p])) not_needed[p].store(true);
  });
  std::vector<std::shared_ptr<const Adjacency>>().swap(graphs);
  parallel_for(busy.size(), threads, [&](std::size_t k) {
    const std::size_t p = busy[k];
    keep_window(part_cands[p], part_sharing[p], problems[p], opt.selection, sels[p], beside[p] ? &wholes[p] : nullptr);
  });
  std::vector<std::vector<std::pair<int, int>>> part_conflicts(parts.size());
  for (std::size_t p = 0; p < parts.size(); ++p) part_conflicts[p] = std::move(problems[p].conflicts);
  // The sharing pairs and the problems were the selection's: the pulls' peak comes later (4 MB of
  // the 148k-quad plate's heap there).
  std::vector<std::vector<Sharing>>().swap(part_sharing);
  std::vector<SelectionProblem>().swap(problems);
  // So were the candidates' shapes: what is left of the pass reads a candidate's quads and
  // nodes off its lassos (for_each_quad; a quad the pass has not touched keeps its corners).
  for (Candidate& c : cands) {
    std::vector<std::uint32_t>().swap(c.quads);
    std::vector<std::uint32_t>().swap(c.nodes);
  }
  std::vector<int> chosen;
  std::vector<std::uint8_t> is_chosen(cands.size(), 0);
  for (std::size_t p = 0; p < parts.size(); ++p) {
    const Selection& sel = sels[p];
    if (of_part[p].empty()) continue;
    pr.bb_nodes += sel.nodes_explored;
    pr.bb_optimal = pr.bb_optimal && sel.optimal;
    pr.bb_components += sel.components;
    for (int c : sel.chosen) {
      const double q = cands[static_cast<std::size_t>(of_part[p][static_cast<std::size_t>(c)])].quality;
      pr.projected_min_quality = pr.chosen == 0 ? q : std::min(pr.projected_min_quality, q);
      ++pr.chosen;
      const int g = of_part[p][static_cast<std::size_t>(c)];
      chosen.push_back(g);
      is_chosen[static_cast<std::size_t>(g)] = 1;
    }
  }
  std::sort(chosen.begin(), chosen.end());
  pr.seconds_selection += since(t);
  if (chosen.empty()) return;

  // A candidate's quads, each as often as its lassos hold it.
  auto for_each_quad = [&](const Candidate& c, const auto& f) {
    for (std::size_t k = 0; k < c.size(); ++k)
      for (Quad q : lasso_at(static_cast<std::size_t>(c.lasso_at(k))).lasso.quads) f(q);
  };

  // Clusters: chosen candidates that share a node are pulled together, as one stitch.
  t = Clock::now();
  auto make_clusters = [&](const std::vector<int>& picked) {
    std::vector<std::pair<std::uint32_t, int>> at;  // (node, index in picked)
    for (std::size_t k = 0; k < picked.size(); ++k)
      for_each_quad(cands[static_cast<std::size_t>(picked[k])], [&](Quad q) {
        for (int i = 0; i < 4; ++i) at.emplace_back(m.corner(q, i).idx(), static_cast<int>(k));
      });
    std::sort(at.begin(), at.end());
    std::vector<int> parent(picked.size());
    for (std::size_t k = 0; k < parent.size(); ++k) parent[k] = static_cast<int>(k);
    auto root = [&](int x) {
      while (parent[static_cast<std::size_t>(x)] != x) x = parent[static_cast<std::size_t>(x)];
      return x;
    };
    for (std::size_t a = 1; a < at.size(); ++a)
      if (at[a].first == at[a - 1].first) {
        const int r1 = root(at[a].second), r2 = root(at[a - 1].second);
        if (r1 != r2) parent[static_cast<std::size_t>(std::max(r1, r2))] = std::min(r1, r2);
      }
    std::map<int, std::size_t> index_of;
    std::vector<Cluster> out;
    for (std::size_t k = 0; k < picked.size(); ++k) {
      const int r = root(static_cast<int>(k));
      auto [it, fresh] = index_of.emplace(r, out.size());
      if (fresh) out.emplace_back();
      Cluster& c = out[it->second];
      const Candidate& cd = cands[static_cast<std::size_t>(picked[k])];
      c.part = cand_part[static_cast<std::size_t>(picked[k])];
      c.candidates.push_back(picked[k]);
      c.projected_removed += cd.removed;
      c.projected_quality = c.candidates.size() == 1 ? cd.quality : std::min(c.projected_quality, cd.quality);
      for (std::size_t i = 0; i < cd.size(); ++i) {
        const Lasso& l = lasso_at(static_cast<std::size_t>(cd.lasso_at(i))).lasso;
        c.pull.lassos.push_back(&l);
        c.pull.plan_ops.push_back(cd.op_at(i));
        c.pull.unit.push_back(static_cast<std::uint32_t>(c.candidates.size() - 1));
        c.seeds.insert(c.seeds.end(), l.quads.begin(), l.quads.end());
      }
      c.pull.floor = asked;
    }
    // A cluster of many lassos (chains of touching lassos can span a whole part) is pulled lasso by
    // lasso: each is an edit group of its own, so that a region restore undoes a neighbourhood and
    // not the whole part. Pulled together they would remove a little more (2% on a frontal plate).
    // Not a lattice: its rings share corner quads, and only stitch together.
    for (Cluster& c : out) {
      bool lattice = false;
      for (int k : c.candidates) lattice = lattice || !cands[static_cast<std::size_t>(k)].lattice.empty();
      c.pull.one_by_one = c.pull.lassos.size() >= 16 && !lattice;
    }
    return out;
  };
  std::vector<Cluster> clusters = make_clusters(chosen);
  PullTally tally;
  for (const Part& part : parts) tally.room.push_back(part.goal + part.tolerance);
  pull_clusters(ctx, clusters, movable, pr, tally);
  // How often the fall-backs are taken: chords and straightened lassos among the accepted pulls.
  auto count_fallbacks = [&](const std::vector<Cluster>& done) {
    for (const Cluster& c : done)
      if (c.accepted)
        for (int i : c.candidates) {
          const Candidate& k = cands[static_cast<std::size_t>(i)];
          if (k.band) ++pr.bands_pulled;
          else if (k.op_at(0) == 2) ++pr.straightened_pulled;
          else if (static_cast<std::size_t>(k.lasso_at(0)) >= first_chord) ++pr.chords_pulled;
        }
  };
  count_fallbacks(clusters);

  // Repair: where a chosen pull was refused, the candidates it kept out (its neighbours in the
  // conflict graph) get their chance, if nothing pulled conflicts with them and the pass has not
  // changed their quads: best ranked first, as the selection ranks them (an uncertain neighbour
  // projected far below its floor takes a place only where no better one wants it), ties in
  // candidate order. A chosen candidate projected to keep its floor, refused only with the
  // cluster it was pulled in (one stitch with lassos that fell short), gets its chance again
  // without them. Up to kRepairRounds rounds: where a repair pull is refused too, the neighbours
  // it kept out get theirs in the next (uncertain candidates rank alike, and the one whose real
  // pull keeps the floor is often the third of its neighbourhood tried).
  std::vector<std::uint8_t> refused(cands.size(), 0), accepted(cands.size(), 0), in_group(cands.size(), 0);
  std::vector<std::uint8_t> tried = is_chosen;
  bool any_refused = false;
  for (const Cluster& c : clusters)
    for (int i : c.candidates) {
      (c.accepted ? accepted : refused)[static_cast<std::size_t>(i)] = 1;
      in_group[static_cast<std::size_t>(i)] = c.candidates.size() > 1;
      any_refused |= !c.accepted;
    }
  // Each part's conflict graph as neighbour lists, made once for the rounds.
  std::vector<Adjacency> part_adj(parts.size());
  for (std::size_t p = 0; p < parts.size() && any_refused; ++p)
    part_adj[p].build(of_part[p].size(), [&](const auto& f) {
      for (auto [a, b] : part_conflicts[p])
        if (a != b) f(a, b);
    });
  Touched touched;
  std::size_t scanned = pass_mark;
  for (int round = 0; round < kRepairRounds && any_refused; ++round) {
    touched_since(j, scanned, touched);
    scanned = j.records().size();
    std::vector<int> picked;
    std::size_t retried = 0;
    for (std::size_t p = 0; p < parts.size(); ++p) {
      if (of_part[p].empty()) continue;
      const std::vector<int>& ids = of_part[p];
      const Adjacency& adj = part_adj[p];
      // What the part may still lose: goal + tolerance less what its pulls really removed.
      std::size_t room = tally.room[p];
      std::vector<std::uint8_t> blocked(ids.size(), 0);
      for (std::size_t k = 0; k < ids.size(); ++k)
        if (accepted[static_cast<std::size_t>(ids[k])])
          for (int b : adj[k]) blocked[static_cast<std::size_t>(b)] = 1;
      std::vector<std::size_t> order(ids.size());
      for (std::size_t k = 0; k < ids.size(); ++k) order[k] = k;
      std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
        return cands[static_cast<std::size_t>(ids[a])].min_quality > cands[static_cast<std::size_t>(ids[b])].min_quality;
      });
      for (const std::size_t k : order) {
        const int g = ids[k];
        const Candidate& c = cands[static_cast<std::size_t>(g)];
        const bool again = round == 0 && is_chosen[static_cast<std::size_t>(g)] && refused[static_cast<std::size_t>(g)] &&
                           in_group[static_cast<std::size_t>(g)] && c.quality >= c.floor - kFloorSlack;
        if ((tried[static_cast<std::size_t>(g)] && !again) || blocked[k]) continue;
        if (c.removed > room) continue;
        bool next_to_refused = again;
        for (int b : adj[k]) next_to_refused |= refused[static_cast<std::size_t>(ids[static_cast<std::size_t>(b)])] != 0;
        if (!next_to_refused) continue;
        bool fresh = true;
        for_each_quad(c, [&](Quad q) {
          fresh = fresh && !touched.quads.contains(q.idx());
          for (int i = 0; i < 4 && fresh; ++i) {
            const Node v = m.corner(q, i);
            fresh = !touched.nodes.contains(v.idx()) && !m.is_deleted(v);
          }
        });
        if (!fresh) continue;
        picked.push_back(g);
        retried += again;
        room -= c.removed;
        for (int b : adj[k]) blocked[static_cast<std::size_t>(b)] = 1;
      }
    }
    if (picked.empty()) break;
    std::sort(picked.begin(), picked.end());
    for (int g : picked) tried[static_cast<std::size_t>(g)] = 1;
    std::vector<Cluster> again = make_clusters(picked);
    PullTally second;
    second.room = tally.room;
    pull_clusters(ctx, again, movable, pr, second);
    count_fallbacks(again);
    pr.repaired += second.pulled;
    tally.add_pulled(second);
    pr.chosen += picked.size() - retried;
    any_refused = false;
    for (const Cluster& c : again)
      for (int i : c.candidates) {
        (c.accepted ? accepted : refused)[static_cast<std::size_t>(i)] = 1;
        if (c.accepted) refused[static_cast<std::size_t>(i)] = 0;
        any_refused |= !c.accepted;
      }
  }
  pr.seconds_pull += since(t);

  // Polish: each pull smooths two rings around its stitch, within its patch; where the quads the
  // pass made or changed are still poor, their nodes and the nodes next to them are smoothed
  // again over the mesh as the whole pass left it, with twice the sweeps. A move is taken only if
  // the worst quality around the node does not drop (smooth.h), so the region's minimum can only
  // rise; only nodes the run may move are listed. An edit group of its own.
  t = Clock::now();
  {
    std::vector<std::uint32_t> changed;
    const auto& recs = j.records();
    for (std::size_t r = pass_mark; r < recs.size(); ++r)
      if (recs[r].kind == EditRecord::Kind::set_corners || recs[r].kind == EditRecord::Kind::add_quad) changed.push_back(recs[r].index);
    std::sort(changed.begin(), changed.end());
    changed.erase(std::unique(changed.begin(), changed.end()), changed.end());
    std::vector<Node> polish, nb;
    for (std::uint32_t i : changed) {
      const Quad q(i);
      if (i >= m.quad_capacity() || m.is_deleted(q) || !(scaled_jacobian(m, q) < kPolishBelow)) continue;
      for (int k = 0; k < 4; ++k) {
        const Node c = m.corner(q, k);
        polish.push_back(c);
        m.neighbours(c, nb);
        polish.insert(polish.end(), nb.begin(), nb.end());
      }
    }
    std::sort(polish.begin(), polish.end());
    polish.erase(std::unique(polish.begin(), polish.end()), polish.end());
    // Any node the run may move (not only those of this pass's region: a pass-1 quad next to
    // a poor one made in pass 2 may have left the region, and its nodes with it).
    polish.erase(std::remove_if(polish.begin(), polish.end(),
                                [&](Node v) { return run_nodes != nullptr && v.idx() < run_nodes->size() && !(*run_nodes)[v.idx()]; }),
                 polish.end());
    if (!polish.empty()) {
      pr.group_marks.push_back(j.mark());
      SmoothOptions so;
      so.iterations = 2 * opt.smooth_iterations;
      smooth_nodes(j, polish, geometry, so);
    }
  }
  pr.seconds_smooth += since(t);
  pr.pulled += tally.pulled;
  pr.refused += tally.refused;
  pr.held_back += tally.held_back;
  pr.removed += tally.removed;
  pr.projected_removed += tally.projected;
  pr.quality_overestimated += tally.overestimated;
  pr.edge_swaps += tally.edge_swaps;
  pr.face_opens += tally.face_opens;
  pr.templates += tally.templates;
}

}  // namespace

namespace {

// Why a pass that removed nothing ends the run: the region's shape gives no lasso (geometry),
// every lasso left would break its quality floor (quality), or every one left removes more than
// the goal's tolerance allows (granularity).
std::string why_stopped(const PassReport& pr) {
  if (pr.candidates == 0) return "no feasible lasso is left (geometry: the region's shape gives no lasso)";
  if (pr.feasible == 0) return "no feasible lasso is left (quality: no lasso left stitches within its quality floor)";
  if (pr.chosen == 0 || (pr.held_back > 0 && pr.refused == 0))
    return "no feasible lasso is left (granularity: every lasso left removes more quads than the goal's tolerance allows)";
  if (pr.held_back > 0)
    return "no feasible lasso is left (quality and granularity: the pulls left either fall below their quality floor or "
           "remove more than the goal's tolerance allows)";
  return "no feasible lasso is left (quality: every pull tried fell below its quality floor)";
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
  rep.min_quality = rep.lowest_floor = opt.min_quality;
  Setup su = setup(m, opt);
  const std::vector<std::uint8_t> run_nodes = nodes_of(m, region.in);

  rep.stop_reason = "the goal is met";
  for (int pass = 1; opt.max_passes <= 0 || pass <= opt.max_passes; ++pass) {
    if (rep.removed + rep.tolerance >= rep.goal) break;
    PassReport pr;
    pr.pass = pass;
    pr.journal_mark = j.mark();
    region.in.resize(m.quad_capacity(), 1);  // quads made by operations belong to the region
    region_quality(m, region, pr.min_quality_before, pr.mean_quality_before);
    PassContext ctx{j, opt, su.geometry, su.po, &run_nodes};
    std::vector<Part> parts(1);
    for (std::size_t i = 0; i < m.quad_capacity(); ++i)
      if (region.in[i] && !m.is_deleted(Quad(static_cast<std::uint32_t>(i)))) parts[0].quads.push_back(Quad(static_cast<std::uint32_t>(i)));
    parts[0].goal = rep.goal - rep.removed;
    parts[0].tolerance = rep.tolerance;
    run_pass(ctx, parts, pr);
    if (pr.chosen == 0) {
      rep.stop_reason = why_stopped(pr);
      break;
    }
    region.in.resize(m.quad_capacity(), 1);
    region_quality(m, region, pr.min_quality_after, pr.mean_quality_after);
    pr.lowest_floor = std::min(pr.lowest_floor, opt.min_quality);
    rep.lowest_floor = std::min(rep.lowest_floor, pr.lowest_floor);
    rep.removed += pr.removed;
    rep.passes.push_back(pr);
    if (opt.progress) opt.progress(pass, rep.removed, live_region_count(m, region));
    if (pr.removed == 0) {
      rep.stop_reason = why_stopped(pr);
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
  rep.min_quality = rep.lowest_floor = opt.min_quality;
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
  // change, and so do its neighbours. The trigger says where coarsening starts; once in the
  // region, a quad stays in it while it is finer than wanted at all, since its part's goal counts
  // it all the way to the wanted size (with the trigger in later passes too, quads that had grown
  // to between wanted / trigger and wanted left the region, and most parts stopped near 75-85% of
  // their goals).
  const std::vector<std::uint8_t> fine_at_start = fine;
  const std::vector<std::uint8_t> run_nodes = nodes_of(m, fine);
  rep.stop_reason = "every part is within tolerance of its goal";
  bool done = false;
  for (int pass = 1; opt.max_passes <= 0 || pass <= opt.max_passes; ++pass) {
    SizeSample s = pass == 1 ? s0 : sample_sizes(m, field, rep.seconds_size_field);
    fine.assign(m.quad_capacity(), 0);
    for (std::size_t i = 0; i < m.quad_capacity(); ++i)
      fine[i] = (i >= fine_at_start.size() || fine_at_start[i]) && too_fine(s, i, pass == 1 ? field.trigger : 1.0);
    int n = 0;
    const std::vector<int> comp = components(m, fine, n);
    std::vector<Part> parts(static_cast<std::size_t>(n));
    std::vector<double> goal(static_cast<std::size_t>(n), 0.0);
    for (std::size_t i = 0; i < comp.size(); ++i) {
      if (comp[i] < 0) continue;
      const double r = s.own[i] / s.wanted[i];
      goal[static_cast<std::size_t>(comp[i])] += 1.0 - r * r;
    }
    // A later pass's goals, counted again on the mesh as it is, can add up to more than the run
    // has left to remove: a quad between 0.7 and 1 of the wanted size still counts part of itself,
    // while one lasso through it takes a whole quad. They are scaled to what is left, so that the
    // run keeps within its goal and tolerance (the 163k bench plate removed 113% of it).
    if (pass > 1) {
      double sum = 0;
      for (double g : goal) sum += g;
      const double left = rep.goal > rep.removed ? static_cast<double>(rep.goal - rep.removed) : 0.0;
      if (sum > left && sum > 0)
        for (double& g : goal) g *= left / sum;
    }
    bool any = false;
    for (std::size_t p = 0; p < parts.size(); ++p) {
      parts[p].goal = static_cast<std::size_t>(std::llround(goal[p]));
      parts[p].tolerance = std::max<std::size_t>(1, static_cast<std::size_t>(std::llround(opt.tolerance_ratio * goal[p])));
      any |= parts[p].goal > parts[p].tolerance;
    }
    for (std::size_t i = 0; i < comp.size(); ++i)
      if (comp[i] >= 0) {
        parts[static_cast<std::size_t>(comp[i])].quads.push_back(Quad(static_cast<std::uint32_t>(i)));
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
    PassContext ctx{j, opt, su.geometry, su.po, &run_nodes};
    run_pass(ctx, parts, pr);
    region.in.resize(m.quad_capacity(), 1);
    region_quality(m, region, pr.min_quality_after, pr.mean_quality_after);
    pr.lowest_floor = std::min(pr.lowest_floor, opt.min_quality);
    rep.lowest_floor = std::min(rep.lowest_floor, pr.lowest_floor);
    rep.removed += pr.removed;
    rep.passes.push_back(pr);
    ever.resize(m.quad_capacity(), 1);
    part_of.resize(m.quad_capacity(), -1);
    if (opt.progress) opt.progress(pass, rep.removed, live_region_count(m, region));
    if (pr.chosen == 0 || pr.removed == 0) {
      rep.stop_reason = why_stopped(pr);
      break;
    }
    // The run's whole goal is within its tolerance: stop, as a --ratio run does. Later passes
    // would only take the last few quads of a part, at the cost of the region's quality and time
    // (the 1M bench square's passes 3 and 4 took its last 1,002 of 375,000 quads and its minimum
    // quality from 0.707 to 0.653).
    if (rep.removed + rep.tolerance >= rep.goal) {
      rep.stop_reason = "the run's goal is met within its tolerance";
      done = true;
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
