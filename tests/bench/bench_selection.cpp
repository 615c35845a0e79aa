// Lasso selection (paper section 4.3) at the sizes met in practice: a region's concentric rings
// plus small rings around single nodes, and random problems with sparse conflicts.
// Counters: nodes = search-tree nodes per solve, optimal = share of solves proven optimal,
// of_subsets = nodes / 2^n; against the exhaustive search on small problems: agree.

#include <benchmark/benchmark.h>

#include <cmath>
#include <cstdint>
#include <random>
#include <vector>

#include "quadlasso/coarsen/selection.h"

using namespace quadlasso;

namespace {

double round2(double x) { return std::round(x * 100.0) / 100.0; }

std::size_t total_removed(const SelectionProblem& p) {
  std::size_t total = 0;
  for (const LassoCandidate& c : p.candidates) total += c.removed;
  return total;
}

// Ring k of the region conflicts with rings k - 1 and k + 1 and removes 4 (n - 2k) quads; each
// small ring removes 8 per concentric ring it overlaps (1 to 3) and conflicts with those and
// with small rings close to it.
SelectionProblem structured_problem(std::size_t rings, std::size_t small, std::uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  SelectionProblem p;
  const std::size_t n = 2 * rings + 1;
  for (std::size_t k = 0; k < rings; ++k) {
    p.candidates.push_back({4 * (n - 2 * k), round2(0.25 + 0.75 * unit(rng))});
    if (k > 0) p.conflicts.emplace_back(static_cast<int>(k - 1), static_cast<int>(k));
  }
  struct Spot {
    std::size_t ring;
    double angle;
  };
  std::vector<Spot> spots;
  for (std::size_t s = 0; s < small; ++s) {
    const Spot spot{std::uniform_int_distribution<std::size_t>(0, rings - 3)(rng), unit(rng)};
    const int id = static_cast<int>(p.candidates.size());
    const std::size_t span = std::uniform_int_distribution<std::size_t>(1, 3)(rng);
    p.candidates.push_back({8 * span, round2(0.25 + 0.75 * unit(rng))});
    for (std::size_t r = 0; r < span; ++r) p.conflicts.emplace_back(id, static_cast<int>(spot.ring + r));
    for (std::size_t o = 0; o < spots.size(); ++o) {
      const double da = std::abs(spots[o].angle - spot.angle);
      const std::size_t dr = spots[o].ring > spot.ring ? spots[o].ring - spot.ring : spot.ring - spots[o].ring;
      if (dr <= 3 && std::min(da, 1.0 - da) < 0.05) p.conflicts.emplace_back(static_cast<int>(rings + o), id);
    }
    spots.push_back(spot);
  }
  p.min_quality = 0.3;
  return p;
}

// Sizes 1..60, qualities in [0, 1] to 0.01, `degree * n / 2` random conflicts, goal uniform up
// to the sum of all sizes, tolerance 0..6.
SelectionProblem random_problem(std::mt19937& rng, std::size_t n, double degree) {
  std::uniform_int_distribution<std::size_t> size(1, 60);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  SelectionProblem p;
  for (std::size_t i = 0; i < n; ++i) p.candidates.push_back({size(rng), round2(unit(rng))});
  std::uniform_int_distribution<int> pick(0, static_cast<int>(n) - 1);
  const auto edges = static_cast<std::size_t>(degree * static_cast<double>(n) / 2.0);
  while (p.conflicts.size() < edges) {
    const int a = pick(rng), b = pick(rng);
    if (a != b) p.conflicts.emplace_back(a, b);
  }
  p.goal = std::uniform_int_distribution<std::size_t>(1, total_removed(p))(rng);
  p.tolerance = std::uniform_int_distribution<std::size_t>(0, 6)(rng);
  p.min_quality = 0.3;
  return p;
}

// Counters: nodes per solve, share of solves proven optimal, and nodes over the number of subsets
// (2^n, n candidates) averaged over the solves: the share of the subsets the search explored.
void run(benchmark::State& state, const std::vector<SelectionProblem>& problems) {
  std::size_t nodes = 0, optimal = 0, solves = 0;
  double share = 0;
  for (auto _ : state) {
    const SelectionProblem& p = problems[solves % problems.size()];
    const Selection s = select_lassos(p);
    benchmark::DoNotOptimize(s.chosen.data());
    nodes += s.nodes_explored;
    optimal += s.optimal ? 1 : 0;
    share += static_cast<double>(s.nodes_explored) / std::exp2(static_cast<double>(p.candidates.size()));
    ++solves;
  }
  state.counters["nodes"] = benchmark::Counter(static_cast<double>(nodes), benchmark::Counter::kAvgIterations);
  state.counters["optimal"] = benchmark::Counter(static_cast<double>(optimal), benchmark::Counter::kAvgIterations);
  state.counters["of_subsets"] = benchmark::Counter(share, benchmark::Counter::kAvgIterations);
}

// 300 concentric + 200 small rings; the argument is the goal in percent of all rings' quads
// (about 49% is the most that can be removed), tolerance 1% of the goal.
void BM_StructuredRings(benchmark::State& state) {
  std::vector<SelectionProblem> problems;
  for (std::uint32_t seed = 1; seed <= 8; ++seed) {
    SelectionProblem p = structured_problem(300, 200, seed);
    p.goal = total_removed(p) * static_cast<std::size_t>(state.range(0)) / 100;
    p.tolerance = p.goal / 100;
    problems.push_back(std::move(p));
  }
  run(state, problems);
}
BENCHMARK(BM_StructuredRings)->Arg(2)->Arg(17)->Arg(30)->Arg(45)->Arg(60)->Unit(benchmark::kMillisecond);

// Random problems: n candidates, average conflict degree range(1) / 10; 32 problems cycled.
void BM_RandomSparse(benchmark::State& state) {
  std::mt19937 rng(static_cast<std::uint32_t>(state.range(0) * 1000 + state.range(1)));
  std::vector<SelectionProblem> problems;
  for (int k = 0; k < 32; ++k)
    problems.push_back(random_problem(rng, static_cast<std::size_t>(state.range(0)), static_cast<double>(state.range(1)) / 10.0));
  run(state, problems);
}
BENCHMARK(BM_RandomSparse)
    ->ArgsProduct({{25, 32, 50, 100, 200, 400}, {20, 30}})
    ->Args({400, 40})
    ->Unit(benchmark::kMillisecond);

// Small random problems (n = range(0) candidates, conflict degree 2 or 3) against every subset:
// `agree` is the share of solves whose value (reaches the goal; then minimum quality; then,
// short of the goal, quads removed) equals the exhaustive optimum's. The exhaustive answers are
// computed once, outside the timed loop.
void BM_AgainstExhaustive(benchmark::State& state) {
  const auto n = static_cast<std::size_t>(state.range(0));
  std::mt19937 rng(static_cast<std::uint32_t>(7000 + n));
  std::vector<SelectionProblem> problems;
  std::vector<Selection> best;
  for (int k = 0; k < 32; ++k) {
    problems.push_back(random_problem(rng, n, k % 2 == 0 ? 2.0 : 3.0));
    best.push_back(select_lassos_exhaustive(problems.back()));
  }
  std::size_t solves = 0, agree = 0;
  for (auto _ : state) {
    const std::size_t i = solves % problems.size();
    const Selection s = select_lassos(problems[i]);
    benchmark::DoNotOptimize(s.chosen.data());
    const Selection& e = best[i];
    agree += s.reaches_goal == e.reaches_goal && s.min_quality == e.min_quality && (e.reaches_goal || s.removed == e.removed);
    ++solves;
  }
  state.counters["agree"] = benchmark::Counter(static_cast<double>(agree), benchmark::Counter::kAvgIterations);
}
BENCHMARK(BM_AgainstExhaustive)->Arg(8)->Arg(12)->Arg(16)->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
