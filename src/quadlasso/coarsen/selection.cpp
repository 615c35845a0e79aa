// Lasso selection (paper section 4.3) as a search over a threshold on quality.
//
// The paper's recursion enumerates feasible sets and prunes with the best one found so far. The
// same objective is reached here in a way that stays fast with hundreds of candidates:
//
//  * The best minimum quality among goal-reaching sets is one of the candidates' qualities, and
//    "some independent set of lassos of quality >= tau removes between goal - tolerance and
//    goal + tolerance quads" only gets harder as tau rises. So tau is found by binary search over
//    the distinct qualities, each probe a yes/no question about one conflict graph.
//  * A probe splits its graph into connected components. Each starts with a local-search set and
//    a clique-cover bound; the sum of the bounds settles many "no" answers at once, and a subset
//    sum over a few ready-made sets per component (components never conflict with each other, so
//    any combination is independent) settles most "yes" answers.
//  * Otherwise the components' maximum-weight independent sets are computed by branch and
//    reduce (reductions, splitting into parts, clique-cover bounds), each asked only for what the
//    others cannot supply, so that a "no" is often proven before any maximum is known.
//  * What is still open is decided by one branch and bound over all components for a total in
//    the window, pruned by the components' maxima, by subset sums of the undecided lassos and by
//    the independent-set search on what remains of the current component.
//  * When no set reaches the goal, the largest removable total is found by the same search in
//    maximizing mode, and then the best minimum quality for exactly that total by a second binary
//    search.

#include "quadlasso/coarsen/selection.h"

#include <algorithm>
#include <cstdint>
#include <limits>
#include <numeric>
#include <optional>
#include <stdexcept>
#include <string>

#include "quadlasso/core/adjacency.h"

namespace quadlasso {
namespace {

using Weight = std::size_t;
constexpr Weight kInfinite = std::numeric_limits<Weight>::max();
// Subset-sum tables larger than this (in 64-bit words) are skipped; the search stays exact, only
// less pruned. 2^20 words is 8 MiB.
constexpr std::size_t kMaxTableWords = std::size_t{1} << 20;

Weight sat_add(Weight a, Weight b) { return a > kInfinite - b ? kInfinite : a + b; }

// ---------------------------------------------------------------------------------------------
// Rows of bits: row r, bit t set when the total t is reachable.
class BitRows {
 public:
  BitRows(std::size_t rows, std::size_t bits)
      : bits_(bits), words_((bits + 63) / 64), data_(rows * words_, 0) {}

  std::size_t bits() const { return bits_; }
  void set(std::size_t row, std::size_t bit) {
    const std::size_t at = row * words_ + bit / 64;
    if (bit < bits_ && at < data_.size()) data_[at] |= std::uint64_t{1} << (bit % 64);
  }
  bool test(std::size_t row, std::size_t bit) const {
    return bit < bits_ && ((cword(row, bit / 64) >> (bit % 64)) & 1U) != 0;
  }
  void copy_row(std::size_t to, std::size_t from) {
    std::copy_n(data_.begin() + static_cast<std::ptrdiff_t>(from * words_), words_,
                data_.begin() + static_cast<std::ptrdiff_t>(to * words_));
  }
  //! row `to` |= row `from` shifted up by `k` bits (truncated). Safe when to == from: words are
  //! written from the top down and each reads only lower words.
  void shift_or(std::size_t to, std::size_t from, std::size_t k) {
    if (k >= bits_ || k == 0) return;
    const std::size_t ws = k / 64, bs = k % 64;
    for (std::size_t j = words_; j-- > ws;) {
      std::uint64_t v = cword(from, j - ws) << bs;
      if (bs != 0 && j - ws >= 1) v |= cword(from, j - ws - 1) >> (64 - bs);
      word(to, j) |= v;
    }
    trim(to);
  }
  //! Lowest set bit in [a, b], or kInfinite.
  std::size_t lowest(std::size_t row, std::size_t a, std::size_t b) const {
    if (b >= bits_) b = bits_ - 1;
    if (a > b) return kInfinite;
    for (std::size_t j = a / 64; j <= b / 64; ++j) {
      std::uint64_t v = cword(row, j);
      if (j == a / 64) v &= ~std::uint64_t{0} << (a % 64);
      if (j == b / 64 && b % 64 != 63) v &= (std::uint64_t{1} << (b % 64 + 1)) - 1;
      if (v != 0) return j * 64 + static_cast<std::size_t>(__builtin_ctzll(v));
    }
    return kInfinite;
  }
  //! Highest set bit in [a, b], or kInfinite.
  std::size_t highest(std::size_t row, std::size_t a, std::size_t b) const {
    if (b >= bits_) b = bits_ - 1;
    if (a > b) return kInfinite;
    for (std::size_t j = b / 64 + 1; j-- > a / 64;) {
      std::uint64_t v = cword(row, j);
      if (j == a / 64) v &= ~std::uint64_t{0} << (a % 64);
      if (j == b / 64 && b % 64 != 63) v &= (std::uint64_t{1} << (b % 64 + 1)) - 1;
      if (v != 0) return j * 64 + 63 - static_cast<std::size_t>(__builtin_clzll(v));
    }
    return kInfinite;
  }

 private:
  std::uint64_t& word(std::size_t row, std::size_t j) { return data_[row * words_ + j]; }
  std::uint64_t cword(std::size_t row, std::size_t j) const { return data_[row * words_ + j]; }
  void trim(std::size_t row) {
    if (bits_ % 64 != 0) word(row, words_ - 1) &= (std::uint64_t{1} << (bits_ % 64)) - 1;
  }
  std::size_t bits_, words_;
  std::vector<std::uint64_t> data_;
};

// The usable candidates (quality >= min_quality, 0 < removed <= goal + tolerance, no conflict with
// themselves), renumbered 0..n-1 in the order of their original indices.
// The neighbour lists of a graph, its own or shared with other selections of the same problem.
struct SharedRows {
  std::shared_ptr<const Adjacency> rows;
  Adjacency::Row operator[](std::size_t v) const { return (*rows)[v]; }
};

struct Graph {
  std::vector<int> original;
  std::vector<Weight> w;
  std::vector<double> q;
  SharedRows adj;
};

struct Budget {
  std::size_t nodes = 0;
  std::size_t max_nodes = 0;
  std::size_t work = 0;      // lassos looked at by the nodes (a node costs about that much)
  std::size_t max_work = 0;
  const std::atomic<bool>* cancel = nullptr;
  bool cancelled() const { return cancel != nullptr && cancel->load(std::memory_order_relaxed); }
  bool spent() const { return nodes >= max_nodes || work >= max_work || cancelled(); }
  bool hit = false;
};

// Per-vertex and per-clique work arrays shared by all searches; `blocked` is zero between searches.
struct Scratch {
  explicit Scratch(std::size_t n)
      : blocked(n, 0), mark(n, 0), clique_of(n, 0), clique_size(n, 0), clique_count(n, 0), count_mark(n, 0),
        near_pick(n, 0) {}
  std::vector<int> blocked;  // number of chosen neighbours
  std::vector<std::uint64_t> mark;
  std::vector<std::size_t> clique_of, clique_size, clique_count;
  std::vector<std::uint64_t> count_mark;
  std::uint64_t stamp = 0;
  std::vector<std::uint64_t> near_pick;  // improve(): == pick_stamp next to a vertex picked so far
  std::uint64_t pick_stamp = 0;
};

//! Upper bound on the weight of an independent set among the unblocked vertices of `first..last`
//! (which must be sorted by decreasing weight): a greedy clique cover, each vertex joining the
//! oldest clique it is adjacent to entirely, and an independent set holds at most one vertex per
//! clique. The first vertex of each clique is its heaviest. Only cliques holding a neighbour are
//! candidates, so the cost is linear in the vertices and edges of the range.
Weight clique_cover_bound(const Graph& g, Scratch& sc, const std::vector<Weight>& w, const int* first,
                          const int* last) {
  const std::uint64_t cover = ++sc.stamp;
  std::size_t cliques = 0;
  Weight bound = 0;
  for (const int* p = first; p != last; ++p) {
    const auto v = static_cast<std::size_t>(*p);
    if (sc.blocked[v] != 0) continue;
    const std::uint64_t probe = ++sc.stamp;
    for (const int u : g.adj[v]) {
      const auto uu = static_cast<std::size_t>(u);
      if (sc.mark[uu] != cover) continue;
      const std::size_t k = sc.clique_of[uu];
      if (sc.count_mark[k] != probe) {
        sc.count_mark[k] = probe;
        sc.clique_count[k] = 0;
      }
      ++sc.clique_count[k];
    }
    std::size_t join = kInfinite;
    for (const int u : g.adj[v]) {
      const auto uu = static_cast<std::size_t>(u);
      if (sc.mark[uu] != cover) continue;
      const std::size_t k = sc.clique_of[uu];
      if (sc.clique_count[k] == sc.clique_size[k] && k < join) join = k;
    }
    if (join == kInfinite) {
      join = cliques++;
      sc.clique_size[join] = 0;
      bound = sat_add(bound, w[v]);
    }
    ++sc.clique_size[join];
    sc.clique_of[v] = join;
    sc.mark[v] = cover;
  }
  return bound;
}

// ---------------------------------------------------------------------------------------------
//! Maximum-weight independent set by branch and reduce, for the components of the conflict
//! graph. Sparse conflict graphs fall apart as lassos are decided, so every node splits its
//! vertices into connected parts and solves them one by one; each node also takes the lassos
//! that some optimum is known to contain, and branches on the lasso with the most conflicts,
//! which splits the graph fastest.
class MaxIndependentSet {
 public:
  MaxIndependentSet(const Graph& g, Scratch& sc, Budget& budget)
      : g_(g), sc_(sc), budget_(budget), member_(g.w.size(), 0),
        queue_mark_(g.w.size(), 0),
        degree_(g.w.size(), 0),
        around_(g.w.size(), 0),
        part_(g.w.size(), 0),
        part_mark_(g.w.size(), 0) {}

  struct Result {
    Weight w = 0;
    std::vector<int> set;
    bool better = false;  //!< w >= need, and then the set is optimal (unless aborted)
  };

  bool aborted = false;

  //! The heaviest independent set of `verts` (sorted by decreasing weight) if it weighs at least
  //! `need`; otherwise better == false, which proves there is none unless the budget ran out.
  //! The set returned is always independent.
  Result solve(const std::vector<int>& verts, Weight need) {
    Result r;
    if (budget_.spent()) {
      budget_.hit = true;
      aborted = true;
      return r;
    }
    ++budget_.nodes;
    budget_.work += verts.size();

    // Reductions. A lasso at least as heavy as all its conflicting lassos together, or as the
    // heaviest of them when they all conflict with each other, is in some optimum: trading the
    // optimum's lassos among its conflicts for it loses nothing. Taking one removes its
    // neighbours, which may make their neighbours reducible in turn (a work list).
    const std::uint64_t in = ++stamp_;
    for (const int v : verts) member_[static_cast<std::size_t>(v)] = in;
    for (const int v : verts) {
      const auto vv = static_cast<std::size_t>(v);
      degree_[vv] = 0;
      around_[vv] = 0;
      for (const int u : g_.adj[vv]) {
        if (member_[static_cast<std::size_t>(u)] != in) continue;
        ++degree_[vv];
        around_[vv] = sat_add(around_[vv], g_.w[static_cast<std::size_t>(u)]);
      }
    }
    std::vector<int> taken;
    Weight offset = 0;
    std::vector<int> work(verts.rbegin(), verts.rend());  // popped from the back: in order
    const std::uint64_t queued = ++stamp_;
    for (const int v : verts) queue_mark_[static_cast<std::size_t>(v)] = queued;
    const auto remove = [&](std::size_t x) {
      member_[x] = 0;
      for (const int y : g_.adj[x]) {
        const auto yy = static_cast<std::size_t>(y);
        if (member_[yy] != in) continue;
        --degree_[yy];
        around_[yy] -= g_.w[x];
        if (queue_mark_[yy] != queued) {
          queue_mark_[yy] = queued;
          work.push_back(y);
        }
      }
    };
    while (!work.empty()) {
      const auto vv = static_cast<std::size_t>(work.back());
      work.pop_back();
      queue_mark_[vv] = 0;
      if (member_[vv] != in) continue;
      bool take = g_.w[vv] >= around_[vv];
      if (!take && degree_[vv] <= 8) take = dominates_clique(vv, in);
      if (!take) continue;
      taken.push_back(static_cast<int>(vv));
      offset += g_.w[vv];
      member_[vv] = 0;
      for (const int u : g_.adj[vv])
        if (member_[static_cast<std::size_t>(u)] == in) remove(static_cast<std::size_t>(u));
    }
    std::vector<int> rest;
    for (const int v : verts)
      if (member_[static_cast<std::size_t>(v)] == in) rest.push_back(v);
    const Weight need_rest = need > offset ? need - offset : 0;
    r.w = offset;
    r.set = taken;
    if (rest.empty()) {
      r.better = offset >= need;
      return r;
    }
    if (clique_cover_bound(g_, sc_, g_.w, rest.data(), rest.data() + rest.size()) < need_rest) return r;

    // Independent parts, smallest first: each must make up what the others' bounds cannot.
    std::vector<std::vector<int>> parts = split(rest, in);
    if (parts.size() > 1) {
      std::stable_sort(parts.begin(), parts.end(),
                       [](const std::vector<int>& a, const std::vector<int>& b) { return a.size() < b.size(); });
      std::vector<Weight> bounds;
      Weight later = 0;
      for (const auto& part : parts) {
        bounds.push_back(clique_cover_bound(g_, sc_, g_.w, part.data(), part.data() + part.size()));
        later = sat_add(later, bounds.back());
      }
      Weight got = 0;
      for (std::size_t k = 0; k < parts.size(); ++k) {
        later -= bounds[k];
        const Weight others = sat_add(got, later);
        const Result pr = solve(parts[k], need_rest > others ? need_rest - others : 0);
        r.w += pr.w;
        r.set.insert(r.set.end(), pr.set.begin(), pr.set.end());
        if (!pr.better) return r;
        got += pr.w;
      }
      r.better = r.w >= need;
      return r;
    }

    // Branch on the lasso with the most conflicts (ties: the heavier, listed first).
    std::size_t pick = 0, pick_degree = 0;
    for (std::size_t k = 0; k < rest.size(); ++k) {
      const std::size_t d = degree_[static_cast<std::size_t>(rest[k])];
      if (d > pick_degree) {
        pick = k;
        pick_degree = d;
      }
    }
    const int v = rest[pick];
    const auto vv = static_cast<std::size_t>(v);
    std::vector<int> without_v, without_nv;
    for (const int u : g_.adj[vv]) member_[static_cast<std::size_t>(u)] = 0;
    for (const int u : rest) {
      if (u == v) continue;
      without_v.push_back(u);
      if (member_[static_cast<std::size_t>(u)] == in) without_nv.push_back(u);
    }
    Result with = solve(without_nv, need_rest > g_.w[vv] ? need_rest - g_.w[vv] : 0);
    with.w += g_.w[vv];
    with.set.push_back(v);
    const Result without = solve(without_v, with.better ? with.w + 1 : need_rest);
    const Result& best = without.better || (!with.better && without.w > with.w) ? without : with;
    r.w += best.w;
    r.set.insert(r.set.end(), best.set.begin(), best.set.end());
    r.better = without.better || with.better;
    return r;
  }

 private:
  // v is at least as heavy as each of its neighbours, and they all conflict with each other.
  bool dominates_clique(std::size_t v, std::uint64_t in) const {
    std::vector<int> nb;
    for (const int u : g_.adj[v]) {
      if (member_[static_cast<std::size_t>(u)] != in) continue;
      if (g_.w[static_cast<std::size_t>(u)] > g_.w[v]) return false;
      nb.push_back(u);
    }
    for (std::size_t a = 0; a < nb.size(); ++a)
      for (std::size_t b = a + 1; b < nb.size(); ++b) {
        const Adjacency::Row la = g_.adj[static_cast<std::size_t>(nb[a])];
        if (!std::binary_search(la.begin(), la.end(), nb[b])) return false;
      }
    return true;
  }

  // Connected parts of `rest` (all marked `in`), each keeping the order of `rest`.
  std::vector<std::vector<int>> split(const std::vector<int>& rest, std::uint64_t in) {
    const std::uint64_t seen = ++stamp_;
    std::size_t parts = 0;
    std::vector<int> queue;
    for (const int s : rest) {
      if (part_stamp(s) == seen) continue;
      queue.assign(1, s);
      set_part(s, seen, parts);
      for (std::size_t k = 0; k < queue.size(); ++k)
        for (const int u : g_.adj[static_cast<std::size_t>(queue[k])]) {
          if (member_[static_cast<std::size_t>(u)] != in || part_stamp(u) == seen) continue;
          set_part(u, seen, parts);
          queue.push_back(u);
        }
      ++parts;
    }
    std::vector<std::vector<int>> out(parts);
    for (const int v : rest) out[part_[static_cast<std::size_t>(v)]].push_back(v);
    return out;
  }
  std::uint64_t part_stamp(int v) const { return part_mark_[static_cast<std::size_t>(v)]; }
  void set_part(int v, std::uint64_t seen, std::size_t part) {
    part_mark_[static_cast<std::size_t>(v)] = seen;
    part_[static_cast<std::size_t>(v)] = part;
  }

  const Graph& g_;
  Scratch& sc_;
  Budget& budget_;
  std::vector<std::uint64_t> member_, queue_mark_;
  std::vector<std::size_t> degree_;  // within the current node, valid until its first child
  std::vector<Weight> around_;       // neighbours' total weight, likewise
  std::vector<std::size_t> part_;
  std::vector<std::uint64_t> part_mark_;
  std::uint64_t stamp_ = 0;
};

// ---------------------------------------------------------------------------------------------
//! One branch and bound: find an independent set whose total lies in [lo, hi] (or, maximizing,
//! the largest such total). Vertices are branched on in `order`, grouped by component; each
//! component is sorted by decreasing weight, so taking a vertex first follows the greedy set.
class Search {
 public:
  Search(const Graph& g, Scratch& sc, Budget& budget, const std::vector<Weight>& w)
      : g_(g), sc_(sc), budget_(budget), w_(w) {}

  // Inputs.
  std::vector<int> order;
  std::vector<std::size_t> comp_of;     // per position
  std::vector<std::size_t> comp_end;    // per component: one past its last position
  std::vector<Weight> comp_bound;       // per component: upper bound on its independent sets
  std::vector<Weight> later;            // per component: sum of the bounds of the components after it
  const BitRows* suffix_sums = nullptr;  // row p: totals of subsets of order[p..] (conflicts ignored)
  MaxIndependentSet* oracle = nullptr;    // exact bound on what the rest of a component can add
  Weight unit = 1;                        // weights w_ are the graph's divided by this
  Weight lo = 1, hi = kInfinite;
  bool maximize = false;

  // Outputs (may be preset with an incumbent: then lo must exceed its total).
  std::vector<int> best;
  Weight best_total = 0;
  bool found = false;
  bool aborted = false;

  void run() {
    if (lo > hi || order.empty()) return;
    dfs(0, 0, 0, kInfinite);
  }

 private:
  // Returns true when the search must stop (answer found, maximum reached or budget spent).
  // Invariant: s < lo.
  bool dfs(std::size_t i, Weight s, Weight s_comp, std::size_t comp) {
    if (budget_.spent()) {
      budget_.hit = true;
      aborted = true;
      return true;
    }
    ++budget_.nodes;
    const std::size_t n = order.size();
    while (i < n && sc_.blocked[static_cast<std::size_t>(order[i])] != 0) ++i;
    if (i == n) return false;
    const std::size_t c = comp_of[i];
    budget_.work += comp_end[c] - i;
    if (c != comp) s_comp = 0;
    const Weight need = lo - s;
    // What the rest can add: the remaining part of this component (clique cover, and never more
    // than its own maximum allows) plus the later components' maxima.
    const Weight here = std::min(
        clique_cover_bound(g_, sc_, w_, order.data() + i, order.data() + comp_end[c]), comp_bound[c] - s_comp);
    const Weight rest = sat_add(here, later[c]);
    if (rest < need) return false;
    // No subset of the undecided lassos, conflicts or not, has a total that fits the window.
    if (suffix_sums != nullptr && suffix_sums->lowest(i, need, std::min(hi - s, rest)) == kInfinite) return false;
    // The cheap bounds pass: ask the independent-set search whether the rest of this component
    // can really supply what the later components cannot. Near the largest removable total this
    // prunes what the clique cover cannot.
    if (oracle != nullptr && need > later[c]) {
      std::vector<int> open;
      for (std::size_t p = i; p < comp_end[c]; ++p)
        if (sc_.blocked[static_cast<std::size_t>(order[p])] == 0) open.push_back(order[p]);
      const bool was = oracle->aborted;
      oracle->aborted = false;
      const bool enough = oracle->solve(open, (need - later[c]) * unit).better;
      const bool stopped = oracle->aborted;
      oracle->aborted = was || stopped;
      if (stopped) {
        aborted = true;
        return true;
      }
      if (!enough) return false;
    }

    const int v = order[i];
    const Weight wv = w_[static_cast<std::size_t>(v)];
    if (wv <= hi - s) {
      take(v);
      const Weight s2 = s + wv;
      bool stop = false;
      if (s2 >= lo) {
        best = current_;
        best_total = s2;
        found = true;
        if (!maximize || s2 == hi) {
          stop = true;
        } else {
          lo = s2 + 1;
        }
      }
      if (!stop) stop = dfs(i + 1, s2, s_comp + wv, c);
      drop(v);
      if (stop) return true;
    }
    return dfs(i + 1, s, s_comp, c);
  }

  void take(int v) {
    current_.push_back(v);
    for (const int u : g_.adj[static_cast<std::size_t>(v)]) ++sc_.blocked[static_cast<std::size_t>(u)];
  }
  void drop(int v) {
    current_.pop_back();
    for (const int u : g_.adj[static_cast<std::size_t>(v)]) --sc_.blocked[static_cast<std::size_t>(u)];
  }

  const Graph& g_;
  Scratch& sc_;
  Budget& budget_;
  const std::vector<Weight>& w_;
  std::vector<int> current_;
};

// ---------------------------------------------------------------------------------------------
struct Component {
  std::vector<int> verts;  // decreasing weight, then increasing index
  std::vector<int> best;   // heaviest independent set found (greedy until solved)
  Weight best_w = 0;
  Weight bound = 0;    // upper bound on any independent set
  bool solved = false;  // searched to the end (bound == best_w), or the budget ran out
  int first = 0;  // smallest vertex, for a deterministic order of components
};

//! The candidates with quality >= tau, split into components. The maximum-weight independent
//! sets are computed only when a question cannot be settled without them.
struct Level {
  std::vector<Component> comps;  // decreasing bound, then smallest vertex
  Weight sum_bounds = 0;
  bool solved = false;
};

struct FindResult {
  bool found = false;
  std::vector<int> set;  // vertices
  Weight total = 0;
};

class Solver {
 public:
  Solver(Graph g, std::size_t max_nodes, std::size_t max_work, const std::atomic<bool>* cancel)
      : g_(std::move(g)), sc_(g_.w.size()), mwis_(g_, sc_, budget_) {
    budget_.max_nodes = max_nodes;
    budget_.max_work = max_work;
    budget_.cancel = cancel;
  }

  const Graph& graph() const { return g_; }
  const Budget& budget() const { return budget_; }

  std::vector<std::vector<int>> components(double tau) const {
    const std::size_t n = g_.w.size();
    std::vector<char> seen(n, 0);
    std::vector<std::vector<int>> out;
    for (std::size_t s = 0; s < n; ++s) {
      if (seen[s] != 0 || !(g_.q[s] >= tau)) continue;
      std::vector<int> comp{static_cast<int>(s)};
      seen[s] = 1;
      for (std::size_t k = 0; k < comp.size(); ++k) {
        for (const int u : g_.adj[static_cast<std::size_t>(comp[k])]) {
          const auto uu = static_cast<std::size_t>(u);
          if (seen[uu] == 0 && g_.q[uu] >= tau) {
            seen[uu] = 1;
            comp.push_back(u);
          }
        }
      }
      out.push_back(std::move(comp));
    }
    return out;
  }

  //! Components with their local-search sets and clique-cover bounds; no search yet.
  Level level(double tau) {
    Level lv;
    std::vector<char> chosen(g_.w.size(), 0);
    std::vector<Weight> against(g_.w.size(), 0);
    for (auto& verts : components(tau)) {
      Component c;
      c.first = *std::min_element(verts.begin(), verts.end());
      std::sort(verts.begin(), verts.end(), [&](int a, int b) {
        const Weight wa = g_.w[static_cast<std::size_t>(a)], wb = g_.w[static_cast<std::size_t>(b)];
        return wa != wb ? wa > wb : a < b;
      });
      c.verts = std::move(verts);
      improve(c, tau, chosen, against);
      c.bound = clique_cover_bound(g_, sc_, g_.w, c.verts.data(), c.verts.data() + c.verts.size());
      c.solved = c.best_w == c.bound;
      lv.comps.push_back(std::move(c));
    }
    arrange(lv);
    return lv;
  }

  //! An independent set of `lv` with total in [lo, hi]; when maximizing, the largest such total.
  //! `found == false` is a proof that none exists unless the budget ran out.
  FindResult find(Level& lv, Weight lo, Weight hi, Weight prefer, bool maximize) {
    FindResult r;
    if (lo == 0) lo = 1;  // the empty set is handled by the caller
    if (lv.comps.empty() || lo > hi) return r;

    // Totals are multiples of the weights' gcd: work in those units (ring sizes are often
    // multiples of 4 or 8, and the window may then hold no multiple at all).
    Weight g = 0;
    for (const Component& c : lv.comps)
      for (const int v : c.verts) g = std::gcd(g, g_.w[static_cast<std::size_t>(v)]);
    const Weight lo_s = lo / g + (lo % g != 0 ? 1 : 0);
    std::vector<Weight> ws(g_.w.size(), 0);
    for (const Component& c : lv.comps)
      for (const int v : c.verts) ws[static_cast<std::size_t>(v)] = g_.w[static_cast<std::size_t>(v)] / g;

    // Cheap answers first: the bounds may rule the window out, a combination of ready-made sets
    // may land in it. Only then are the components searched (just enough to tell whether `lo`
    // is within reach), and the cheap answers retried.
    for (int pass = 0; pass < 2; ++pass) {
      if (pass == 1) {
        if (lv.solved) break;
        solve(lv, lo);
      }
      const Weight hi_s = std::min(hi, lv.sum_bounds) / g;
      if (lo_s > hi_s) return r;
      if (hi_s < kMaxTableWords * 64 && (lv.comps.size() + 1) * (hi_s / 64 + 1) <= kMaxTableWords) {
        FindResult c;
        if (combine_components(lv, ws, lo_s, hi_s, prefer, g, maximize, c) && (!r.found || c.total > r.total)) r = c;
        if (r.found && (!maximize || r.total / g == hi_s)) return r;
      }
    }
    // Exact search over all components.
    const Weight hi_s = std::min(hi, lv.sum_bounds) / g;
    const std::size_t bits = hi_s + 1, words = bits / 64 + 1;
    Search s(g_, sc_, budget_, ws);
    s.oracle = &mwis_;
    s.unit = g;
    s.lo = lo_s;
    s.hi = hi_s;
    s.maximize = maximize;
    if (r.found) {
      s.best = r.set;
      s.best_total = r.total / g;
      s.found = true;
      s.lo = s.best_total + 1;
    }
    for (const Component& c : lv.comps) {
      for (const int v : c.verts) {
        s.order.push_back(v);
        s.comp_of.push_back(s.comp_end.size());
      }
      s.comp_end.push_back(s.order.size());
      s.comp_bound.push_back(c.bound / g);
    }
    s.later.assign(lv.comps.size(), 0);
    for (std::size_t c = lv.comps.size() - 1; c-- > 0;) s.later[c] = sat_add(s.later[c + 1], s.comp_bound[c + 1]);
    std::optional<BitRows> suffix;
    if (hi_s < kMaxTableWords * 64 && (s.order.size() + 1) * words <= kMaxTableWords) {
      suffix.emplace(s.order.size() + 1, bits);
      suffix->set(s.order.size(), 0);
      for (std::size_t p = s.order.size(); p-- > 0;) {
        suffix->copy_row(p, p + 1);
        suffix->shift_or(p, p + 1, ws[static_cast<std::size_t>(s.order[p])]);
      }
      s.suffix_sums = &*suffix;
    }
    s.run();
    r.found = s.found;
    r.set = s.best;
    r.total = s.best_total * g;
    return r;
  }

 private:
  //! A good first set for a component: local search from the empty set, with two moves until
  //! neither applies: a lasso heavier than its chosen neighbours together replaces them (from
  //! nothing, this is the greedy set by weight), and a chosen lasso gives way to the heaviest
  //! independent choice among the neighbours it alone blocks, when they weigh more. Every move
  //! gains weight, so this ends; a good set early lets the search prune sooner. Only lassos of
  //! quality >= tau (this component's) are chosen. `chosen` and `against` (the chosen
  //! neighbours' weight) are zero on entry and on return.
  void improve(Component& c, double tau, std::vector<char>& chosen, std::vector<Weight>& against) {
    const auto flip = [&](std::size_t v, bool in) {
      chosen[v] = in ? 1 : 0;
      for (const int u : g_.adj[v]) {
        const auto uu = static_cast<std::size_t>(u);
        against[uu] = in ? against[uu] + g_.w[v] : against[uu] - g_.w[v];
        sc_.blocked[uu] += in ? 1 : -1;
      }
    };
    const auto heavier = [&](int a, int b) {
      const Weight wa = g_.w[static_cast<std::size_t>(a)], wb = g_.w[static_cast<std::size_t>(b)];
      return wa != wb ? wa > wb : a < b;
    };
    std::vector<int> freed, pick;
    for (bool moved = true; moved;) {
      moved = false;
      for (const int v : c.verts) {
        const auto vv = static_cast<std::size_t>(v);
        if (chosen[vv] == 0) {
          if (g_.w[vv] <= against[vv]) continue;
          for (const int u : g_.adj[vv])
            if (chosen[static_cast<std::size_t>(u)] != 0) flip(static_cast<std::size_t>(u), false);
          flip(vv, true);
          moved = true;
          continue;
        }
        freed.clear();
        for (const int u : g_.adj[vv])
          if (chosen[static_cast<std::size_t>(u)] == 0 && sc_.blocked[static_cast<std::size_t>(u)] == 1 &&
              g_.q[static_cast<std::size_t>(u)] >= tau)
            freed.push_back(u);
        if (freed.size() < 2) continue;
        std::sort(freed.begin(), freed.end(), heavier);
        // The heaviest first, each unless next to one picked before (the graph is symmetric: the
        // picked vertices stamp their neighbours).
        pick.clear();
        const std::uint64_t ps = ++sc_.pick_stamp;
        Weight gain = 0;
        for (const int u : freed) {
          if (sc_.near_pick[static_cast<std::size_t>(u)] == ps) continue;
          pick.push_back(u);
          gain += g_.w[static_cast<std::size_t>(u)];
          for (const int x : g_.adj[static_cast<std::size_t>(u)]) sc_.near_pick[static_cast<std::size_t>(x)] = ps;
        }
        if (gain <= g_.w[vv]) continue;
        flip(vv, false);
        for (const int u : pick) flip(static_cast<std::size_t>(u), true);
        moved = true;
      }
    }
    c.best.clear();
    c.best_w = 0;
    for (const int v : c.verts) {
      const auto vv = static_cast<std::size_t>(v);
      if (chosen[vv] == 0) continue;
      c.best.push_back(v);
      c.best_w += g_.w[vv];
    }
    for (const int v : c.best) flip(static_cast<std::size_t>(v), false);
  }

  void arrange(Level& lv) const {
    std::sort(lv.comps.begin(), lv.comps.end(), [](const Component& a, const Component& b) {
      return a.bound != b.bound ? a.bound > b.bound : a.first < b.first;
    });
    lv.sum_bounds = 0;
    lv.solved = true;
    for (const Component& c : lv.comps) {
      lv.sum_bounds = sat_add(lv.sum_bounds, c.bound);
      lv.solved = lv.solved && c.solved;
    }
  }

  //! Maximum-weight independent sets of the components, or a proof that together they weigh
  //! less than `need`: components are searched smallest first, each asked only for what the
  //! others' bounds cannot supply, and the first that falls short ends it (its bound drops to
  //! what it was shown not to reach). A component whose search ran out of budget keeps its best
  //! set and its clique-cover bound.
  void solve(Level& lv, Weight need) {
    std::vector<std::size_t> by_size(lv.comps.size());
    std::iota(by_size.begin(), by_size.end(), 0);
    std::stable_sort(by_size.begin(), by_size.end(),
                     [&](std::size_t a, std::size_t b) { return lv.comps[a].verts.size() < lv.comps[b].verts.size(); });
    Weight later = lv.sum_bounds, got = 0;
    for (const std::size_t k : by_size) {
      Component& c = lv.comps[k];
      later -= c.bound;
      if (!c.solved) {
        const Weight others = sat_add(got, later);
        const Weight share = need > others ? need - others : 0;
        const Weight ask = std::max(share, c.best_w + 1);
        mwis_.aborted = false;
        MaxIndependentSet::Result m = mwis_.solve(c.verts, ask);
        if (m.w > c.best_w) {
          c.best = std::move(m.set);
          c.best_w = m.w;
        }
        if (mwis_.aborted) {
          c.solved = true;  // nothing more to learn within the budget
        } else if (m.better || ask == c.best_w + 1) {
          // Either optimal, or nothing reaches `ask` and a set of weight ask - 1 is known.
          c.bound = c.best_w;
          c.solved = true;
        } else {
          c.bound = std::min(c.bound, ask - 1);
          break;
        }
      }
      got = sat_add(got, c.bound);
    }
    arrange(lv);
  }

  //! Subset sum over a few independent sets per component (empty, its heaviest set, that set's
  //! prefixes, suffixes and one-vertex removals, single vertices): any choice of one per
  //! component is independent. Picks the total in [lo_s, hi_s] nearest `prefer` (largest when
  //! maximizing). Returns false when no combination lands in the window.
  bool combine_components(const Level& lv, const std::vector<Weight>& ws, Weight lo_s, Weight hi_s, Weight prefer,
                          Weight g, bool maximize, FindResult& r) const {
    struct Offer {
      Weight w;
      int kind;  // 0: best prefix of length k, 1: best suffix from k, 2: best without k, 3: vertex k
      std::size_t k;
    };
    const std::size_t nc = lv.comps.size();
    BitRows layers(nc + 1, hi_s + 1);
    layers.set(0, 0);
    std::vector<std::vector<Offer>> offers(nc);
    for (std::size_t ci = 0; ci < nc; ++ci) {
      const Component& c = lv.comps[ci];
      std::vector<Offer>& menu = offers[ci];
      Weight best = 0;
      for (const int v : c.best) best += ws[static_cast<std::size_t>(v)];
      Weight acc = 0;
      for (std::size_t k = 0; k < c.best.size(); ++k) {
        acc += ws[static_cast<std::size_t>(c.best[k])];
        menu.push_back({acc, 0, k + 1});
        menu.push_back({best - ws[static_cast<std::size_t>(c.best[k])], 2, k});
      }
      acc = 0;
      for (std::size_t k = c.best.size(); k-- > 1;) {
        acc += ws[static_cast<std::size_t>(c.best[k])];
        menu.push_back({acc, 1, k});
      }
      for (std::size_t k = 0; k < c.verts.size(); ++k) menu.push_back({ws[static_cast<std::size_t>(c.verts[k])], 3, k});
      // One offer per total (the first listed), and only totals that fit.
      std::stable_sort(menu.begin(), menu.end(), [](const Offer& a, const Offer& b) { return a.w < b.w; });
      menu.erase(std::unique(menu.begin(), menu.end(), [](const Offer& a, const Offer& b) { return a.w == b.w; }),
                 menu.end());
      menu.erase(std::remove_if(menu.begin(), menu.end(), [&](const Offer& o) { return o.w == 0 || o.w > hi_s; }),
                 menu.end());
      layers.copy_row(ci + 1, ci);
      for (const Offer& o : menu) layers.shift_or(ci + 1, ci, o.w);
    }
    Weight t = kInfinite;
    if (maximize) {
      t = layers.highest(nc, lo_s, hi_s);
    } else {
      // Nearest to the goal; ties go to the smaller total.
      const Weight p = std::clamp(prefer / g, lo_s, hi_s);
      const Weight below = layers.highest(nc, lo_s, p);
      const Weight above = layers.lowest(nc, p, hi_s);
      if (below == kInfinite) {
        t = above;
      } else if (above == kInfinite) {
        t = below;
      } else {
        const Weight db = prefer > below * g ? prefer - below * g : below * g - prefer;
        const Weight da = above * g > prefer ? above * g - prefer : prefer - above * g;
        t = da < db ? above : below;
      }
    }
    if (t == kInfinite) return false;

    r.found = true;
    r.total = t * g;
    r.set.clear();
    for (std::size_t ci = nc; ci-- > 0;) {
      if (layers.test(ci, t)) continue;  // this component contributes nothing
      const Component& c = lv.comps[ci];
      for (const Offer& o : offers[ci]) {
        if (o.w > t || !layers.test(ci, t - o.w)) continue;
        switch (o.kind) {
          case 0: r.set.insert(r.set.end(), c.best.begin(), c.best.begin() + static_cast<std::ptrdiff_t>(o.k)); break;
          case 1: r.set.insert(r.set.end(), c.best.begin() + static_cast<std::ptrdiff_t>(o.k), c.best.end()); break;
          case 2:
            for (std::size_t k = 0; k < c.best.size(); ++k)
              if (k != o.k) r.set.push_back(c.best[k]);
            break;
          default: r.set.push_back(c.verts[o.k]); break;
        }
        t -= o.w;
        break;
      }
    }
    return true;
  }

  Graph g_;
  Scratch sc_;
  Budget budget_;
  MaxIndependentSet mwis_;
};

// ---------------------------------------------------------------------------------------------
struct Limits {
  Weight lower = 0;  // goal - tolerance, saturating at 0
  Weight upper = 0;  // goal + tolerance, saturating
};

Limits limits_of(const SelectionProblem& p) {
  return {p.goal > p.tolerance ? p.goal - p.tolerance : 0, sat_add(p.goal, p.tolerance)};
}

void check_conflicts(const SelectionProblem& p) {
  const std::size_t n = p.candidates.size();
  for (const auto& [a, b] : p.conflicts) {
    if (a < 0 || b < 0 || static_cast<std::size_t>(a) >= n || static_cast<std::size_t>(b) >= n)
      throw std::invalid_argument("select_lassos: conflict (" + std::to_string(a) + ", " + std::to_string(b) +
                                  ") names a candidate out of range");
  }
}

//! Candidates that can be part of a feasible set and can change its value.
// (`counts`, when given, in place of the candidates' `removed`: SelectionOptions::counts.)
Weight count_of(const SelectionProblem& p, const std::vector<std::size_t>* counts, std::size_t i) {
  return counts != nullptr ? (*counts)[i] : p.candidates[i].removed;
}

std::vector<char> usable_candidates(const SelectionProblem& p, Weight upper, const std::vector<std::size_t>* counts = nullptr) {
  std::vector<char> ok(p.candidates.size(), 0);
  for (std::size_t i = 0; i < p.candidates.size(); ++i) {
    const LassoCandidate& c = p.candidates[i];
    const Weight w = count_of(p, counts, i);
    ok[i] = c.quality >= p.min_quality && w > 0 && w <= upper ? 1 : 0;
  }
  for (const auto& [a, b] : p.conflicts)
    if (a == b) ok[static_cast<std::size_t>(a)] = 0;
  return ok;
}

Graph build_graph(const SelectionProblem& p, Weight upper, const std::vector<std::size_t>* counts,
                  const std::shared_ptr<const Adjacency>& shared) {
  const std::vector<char> ok = usable_candidates(p, upper, counts);
  Graph g;
  std::vector<int> local(p.candidates.size(), -1);
  for (std::size_t i = 0; i < p.candidates.size(); ++i) {
    if (ok[i] == 0) continue;
    local[i] = static_cast<int>(g.original.size());
    g.original.push_back(static_cast<int>(i));
    g.w.push_back(count_of(p, counts, i));
    g.q.push_back(p.candidates[i].quality);
  }
  if (shared != nullptr && g.original.size() == p.candidates.size()) {
    g.adj.rows = shared;  // every candidate usable: local and original indices are the same
    return g;
  }
  auto rows = std::make_shared<Adjacency>();
  rows->build(g.original.size(), [&](const auto& f) {
    for (const auto& [a, b] : p.conflicts) {
      const int la = local[static_cast<std::size_t>(a)], lb = local[static_cast<std::size_t>(b)];
      if (la >= 0 && lb >= 0 && la != lb) f(la, lb);
    }
  });
  g.adj.rows = std::move(rows);
  return g;
}

std::size_t count_components(std::size_t n, const std::vector<std::pair<int, int>>& edges) {
  std::vector<std::size_t> parent(n);
  std::iota(parent.begin(), parent.end(), 0);
  auto root = [&](std::size_t x) {
    while (parent[x] != x) x = parent[x] = parent[parent[x]];
    return x;
  };
  std::size_t count = n;
  for (const auto& [a, b] : edges) {
    const std::size_t ra = root(static_cast<std::size_t>(a)), rb = root(static_cast<std::size_t>(b));
    if (ra != rb) {
      parent[ra] = rb;
      --count;
    }
  }
  return count;
}

Selection describe(const SelectionProblem& p, std::vector<int> chosen, Weight lower, const std::vector<std::size_t>* counts = nullptr) {
  Selection s;
  std::sort(chosen.begin(), chosen.end());
  s.chosen = std::move(chosen);
  bool any = false;
  for (const int i : s.chosen) {
    const LassoCandidate& c = p.candidates[static_cast<std::size_t>(i)];
    s.removed += count_of(p, counts, static_cast<std::size_t>(i));
    s.min_quality = any ? std::min(s.min_quality, c.quality) : c.quality;
    any = true;
  }
  s.reaches_goal = s.removed >= lower;
  return s;
}

}  // namespace

// ---------------------------------------------------------------------------------------------
Selection select_lassos(const SelectionProblem& problem, const SelectionOptions& options) {
  check_conflicts(problem);
  const Limits lim = limits_of(problem);
  std::size_t max_work = options.max_work;
  if (options.max_work_per_candidate != std::numeric_limits<std::size_t>::max()) {
    const std::size_t n = problem.candidates.size();
    const std::size_t scaled =
        n > 0 && options.max_work_per_candidate > std::numeric_limits<std::size_t>::max() / n ? std::numeric_limits<std::size_t>::max()
                                                                                              : options.max_work_per_candidate * n;
    max_work = std::min(max_work, std::max(options.min_work, scaled));
  }
  if (options.counts != nullptr && options.counts->size() != problem.candidates.size())
    throw std::invalid_argument("select_lassos: counts for " + std::to_string(options.counts->size()) + " candidates, not " +
                                std::to_string(problem.candidates.size()));
  Solver solver(build_graph(problem, lim.upper, options.counts, options.graph), options.max_nodes, max_work, options.cancel);
  const Graph& g = solver.graph();

  // The distinct qualities, ascending: the thresholds tau to search over.
  std::vector<double> taus = g.q;
  std::sort(taus.begin(), taus.end());
  taus.erase(std::unique(taus.begin(), taus.end()), taus.end());
  const auto tau_index = [&](const std::vector<int>& set) {
    double m = std::numeric_limits<double>::infinity();
    for (const int v : set) m = std::min(m, g.q[static_cast<std::size_t>(v)]);
    return static_cast<std::size_t>(std::lower_bound(taus.begin(), taus.end(), m) - taus.begin());
  };
  // Largest threshold at which `feasible_at` still finds a set, knowing `known` does: binary
  // search, each success moving up to the minimum quality of the set it found.
  const auto raise_threshold = [&](std::vector<int> known, const auto& feasible_at) {
    std::size_t lo = tau_index(known), hi = taus.size() - 1;
    while (lo < hi && !solver.budget().cancelled()) {
      const std::size_t mid = lo + (hi - lo + 1) / 2;
      Level lv = solver.level(taus[mid]);
      FindResult r = feasible_at(lv);
      if (r.found) {
        known = std::move(r.set);
        lo = std::max(mid, tau_index(known));
      } else {
        hi = mid - 1;
      }
    }
    return known;
  };
  const auto to_original = [&](const std::vector<int>& set) {
    std::vector<int> out;
    for (const int v : set) out.push_back(g.original[static_cast<std::size_t>(v)]);
    return out;
  };
  const auto finish = [&](const std::vector<int>& set) {
    Selection s = describe(problem, to_original(set), lim.lower, options.counts);
    s.nodes_explored = solver.budget().nodes;
    s.optimal = !solver.budget().hit;
    s.components = solver.components(-std::numeric_limits<double>::infinity()).size();
    return s;
  };

  // The empty set reaches a goal within tolerance of zero, and nothing beats its quality.
  if (lim.lower == 0 || g.w.empty()) return finish({});

  Level base = solver.level(-std::numeric_limits<double>::infinity());
  const auto reach = [&](Level& lv) { return solver.find(lv, lim.lower, lim.upper, problem.goal, false); };
  FindResult first = reach(base);
  const bool proven_unreachable = !first.found && !solver.budget().hit;

  // Goal not reached: the largest total first (below goal - tolerance when that is proven
  // unreachable), then the best minimum quality at exactly that total.
  if (!first.found) {
    const Weight cap = proven_unreachable ? lim.lower - 1 : lim.upper;
    first = solver.find(base, 1, cap, cap, true);
    if (!first.found) return finish({});
    if (first.total < lim.lower) {
      const Weight total = first.total;
      return finish(raise_threshold(std::move(first.set), [&](Level& lv) {
        return solver.find(lv, total, total, total, false);
      }));
    }
  }
  return finish(raise_threshold(std::move(first.set), reach));
}

// ---------------------------------------------------------------------------------------------
std::shared_ptr<const Adjacency> conflict_graph(const SelectionProblem& problem) {
  check_conflicts(problem);
  auto rows = std::make_shared<Adjacency>();
  rows->build(problem.candidates.size(), [&](const auto& f) {
    for (const auto& [a, b] : problem.conflicts)
      if (a != b) f(a, b);
  });
  return rows;
}

// ---------------------------------------------------------------------------------------------
Selection select_lassos_exhaustive(const SelectionProblem& problem) {
  check_conflicts(problem);
  const std::size_t n = problem.candidates.size();
  if (n > 24) throw std::invalid_argument("select_lassos_exhaustive: more than 24 candidates");
  const Limits lim = limits_of(problem);

  std::vector<std::uint32_t> conflict(n, 0);
  for (const auto& [a, b] : problem.conflicts) {
    conflict[static_cast<std::size_t>(a)] |= std::uint32_t{1} << b;
    conflict[static_cast<std::size_t>(b)] |= std::uint32_t{1} << a;
  }

  // The ranking of the header, the empty set having an infinite minimum quality.
  struct Value {
    bool reaches;
    Weight removed;
    double quality;
  };
  const auto better = [](const Value& a, const Value& b) {  // strictly better
    if (a.reaches != b.reaches) return a.reaches;
    if (!a.reaches && a.removed != b.removed) return a.removed > b.removed;
    return a.quality > b.quality;
  };
  const auto equal = [&](const Value& a, const Value& b) { return !better(a, b) && !better(b, a); };
  // Sorted index lists compared lexicographically, from the lowest index where the sets differ.
  const auto lex_less = [](std::uint32_t a, std::uint32_t b) {
    const std::uint32_t d = (a ^ b) & (~(a ^ b) + 1);
    const std::uint32_t above = ~((d << 1) - 1);
    return (a & d) != 0 ? (b & above) != 0 : (a & above) == 0;
  };

  std::uint32_t best_mask = 0;
  Value best{lim.lower == 0, 0, std::numeric_limits<double>::infinity()};
  const std::uint32_t end = std::uint32_t{1} << n;
  for (std::uint32_t mask = 1; mask < end; ++mask) {
    Value v{false, 0, std::numeric_limits<double>::infinity()};
    bool feasible = true;
    for (std::size_t i = 0; i < n && feasible; ++i) {
      if ((mask >> i & 1U) == 0) continue;
      const LassoCandidate& c = problem.candidates[i];
      feasible = (conflict[i] & mask) == 0 && c.quality >= problem.min_quality && c.removed <= lim.upper - v.removed;
      v.removed += c.removed;
      v.quality = std::min(v.quality, c.quality);
    }
    if (!feasible) continue;
    v.reaches = v.removed >= lim.lower;
    if (better(v, best) || (equal(v, best) && lex_less(mask, best_mask))) {
      best = v;
      best_mask = mask;
    }
  }

  std::vector<int> chosen;
  for (std::size_t i = 0; i < n; ++i)
    if ((best_mask >> i & 1U) != 0) chosen.push_back(static_cast<int>(i));
  Selection s = describe(problem, std::move(chosen), lim.lower);
  s.nodes_explored = static_cast<std::size_t>(end);
  s.optimal = true;
  const std::vector<char> ok = usable_candidates(problem, lim.upper);
  std::vector<int> index(n, -1);
  int m = 0;
  for (std::size_t i = 0; i < n; ++i)
    if (ok[i] != 0) index[i] = m++;
  std::vector<std::pair<int, int>> edges;
  for (const auto& [a, b] : problem.conflicts)
    if (ok[static_cast<std::size_t>(a)] != 0 && ok[static_cast<std::size_t>(b)] != 0)
      edges.emplace_back(index[static_cast<std::size_t>(a)], index[static_cast<std::size_t>(b)]);
  s.components = count_components(static_cast<std::size_t>(m), edges);
  return s;
}

}  // namespace quadlasso
