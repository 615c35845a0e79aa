// Lasso selection (paper section 4.3): small problems with known answers, agreement with the
// exhaustive search on random problems, node counts far below the number of subsets, and a
// structured problem of the size met in practice.

#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <iostream>
#include <limits>
#include <random>
#include <set>
#include <string>

#include "quadlasso/coarsen/selection.h"

using namespace quadlasso;

namespace {

SelectionProblem problem(std::vector<std::pair<std::size_t, double>> cands, std::vector<std::pair<int, int>> conflicts,
                         std::size_t goal, std::size_t tolerance, double min_quality = 0.3) {
  SelectionProblem p;
  for (const auto& [removed, quality] : cands) p.candidates.push_back({removed, quality});
  p.conflicts = std::move(conflicts);
  p.goal = goal;
  p.tolerance = tolerance;
  p.min_quality = min_quality;
  return p;
}

// Every claim a Selection makes about itself, and the feasibility rule of the header.
::testing::AssertionResult feasible(const SelectionProblem& p, const Selection& s) {
  const std::size_t upper = p.goal + p.tolerance;
  const std::size_t lower = p.goal > p.tolerance ? p.goal - p.tolerance : 0;
  if (!std::is_sorted(s.chosen.begin(), s.chosen.end()) ||
      std::adjacent_find(s.chosen.begin(), s.chosen.end()) != s.chosen.end())
    return ::testing::AssertionFailure() << "chosen is not sorted and unique";
  std::size_t removed = 0;
  double quality = 0;
  for (std::size_t k = 0; k < s.chosen.size(); ++k) {
    const int i = s.chosen[k];
    if (i < 0 || static_cast<std::size_t>(i) >= p.candidates.size())
      return ::testing::AssertionFailure() << "index " << i << " out of range";
    const LassoCandidate& c = p.candidates[static_cast<std::size_t>(i)];
    if (!(c.quality >= p.min_quality)) return ::testing::AssertionFailure() << "lasso " << i << " below min_quality";
    removed += c.removed;
    quality = k == 0 ? c.quality : std::min(quality, c.quality);
  }
  const std::set<int> in(s.chosen.begin(), s.chosen.end());
  for (const auto& [a, b] : p.conflicts)
    if (in.count(a) != 0 && in.count(b) != 0)
      return ::testing::AssertionFailure() << "conflicting lassos " << a << " and " << b << " both chosen";
  if (removed > upper) return ::testing::AssertionFailure() << "removes " << removed << " > " << upper;
  if (removed != s.removed) return ::testing::AssertionFailure() << "removed says " << s.removed << ", is " << removed;
  if (quality != s.min_quality)
    return ::testing::AssertionFailure() << "min_quality says " << s.min_quality << ", is " << quality;
  if (s.reaches_goal != (removed >= lower)) return ::testing::AssertionFailure() << "reaches_goal is wrong";
  return ::testing::AssertionSuccess();
}

// The objective value: what must agree with the exhaustive search when ties are possible.
::testing::AssertionResult same_value(const Selection& a, const Selection& b) {
  if (a.reaches_goal != b.reaches_goal) return ::testing::AssertionFailure() << "reaches_goal differs";
  if (!a.reaches_goal && a.removed != b.removed)
    return ::testing::AssertionFailure() << "removed " << a.removed << " vs " << b.removed;
  if (a.min_quality != b.min_quality)
    return ::testing::AssertionFailure() << "min_quality " << a.min_quality << " vs " << b.min_quality;
  return ::testing::AssertionSuccess();
}

std::string describe(const SelectionProblem& p) {
  std::string s = "goal " + std::to_string(p.goal) + " tol " + std::to_string(p.tolerance) + " minq " +
                  std::to_string(p.min_quality) + "\n";
  for (const LassoCandidate& c : p.candidates) s += "(" + std::to_string(c.removed) + ", " + std::to_string(c.quality) + ") ";
  s += "\nconflicts:";
  for (const auto& [a, b] : p.conflicts) s += " " + std::to_string(a) + "-" + std::to_string(b);
  return s;
}

double round2(double x) { return std::round(x * 100.0) / 100.0; }

// Sizes 1..60, qualities in [0, 1] to 0.01 (so ties happen), conflict density 0..1, goals from
// tiny to beyond everything.
SelectionProblem random_problem(std::mt19937& rng, std::size_t n) {
  std::uniform_int_distribution<std::size_t> size(1, 60);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  SelectionProblem p;
  std::size_t total = 0;
  for (std::size_t i = 0; i < n; ++i) {
    p.candidates.push_back({size(rng), round2(unit(rng))});
    total += p.candidates.back().removed;
  }
  const double density = unit(rng);
  for (std::size_t a = 0; a < n; ++a)
    for (std::size_t b = a + 1; b < n; ++b)
      if (unit(rng) < density) p.conflicts.emplace_back(static_cast<int>(a), static_cast<int>(b));
  p.goal = std::uniform_int_distribution<std::size_t>(1, total + total / 5 + 1)(rng);
  p.tolerance = std::uniform_int_distribution<std::size_t>(0, 6)(rng);
  const double levels[] = {0.0, 0.3, 0.5};
  p.min_quality = levels[std::uniform_int_distribution<int>(0, 2)(rng)];
  return p;
}

// The real use: concentric rings of a region (ring k conflicts with rings k - 1 and k + 1, sizes
// shrink like 4 (n - 2k)), and small rings around single nodes, each overlapping 1 to 3
// concentric rings and conflicting with small rings close to it.
SelectionProblem structured_problem(std::size_t rings, std::size_t small, std::uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  SelectionProblem p;
  const std::size_t n = 2 * rings + 1;
  std::size_t total = 0;
  for (std::size_t k = 0; k < rings; ++k) {
    p.candidates.push_back({4 * (n - 2 * k), round2(0.25 + 0.75 * unit(rng))});
    total += p.candidates.back().removed;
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
  p.goal = total / 6;
  p.tolerance = p.goal / 100;
  p.min_quality = 0.3;
  return p;
}

}  // namespace

// ---------------------------------------------------------------------------------------------
TEST(Selection, EmptyProblem) {
  const SelectionProblem p = problem({}, {}, 10, 2);
  const Selection s = select_lassos(p);
  EXPECT_TRUE(s.chosen.empty());
  EXPECT_FALSE(s.reaches_goal);
  EXPECT_EQ(s.removed, 0U);
  EXPECT_EQ(s.min_quality, 0.0);
  EXPECT_TRUE(s.optimal);
  EXPECT_EQ(s.components, 0U);
  EXPECT_TRUE(same_value(s, select_lassos_exhaustive(p)));
}

TEST(Selection, GoalWithinToleranceOfZeroPullsNothing) {
  // Removing nothing already lies within the tolerance, and no lasso beats its quality.
  const SelectionProblem p = problem({{5, 0.9}, {3, 0.8}}, {}, 2, 2);
  const Selection s = select_lassos(p);
  EXPECT_TRUE(s.chosen.empty());
  EXPECT_TRUE(s.reaches_goal);
  EXPECT_EQ(select_lassos_exhaustive(p).chosen, s.chosen);
}

TEST(Selection, ReachesGoalWithTheRightCombination) {
  // 10 + 7 = 17 is the only way into [16, 18].
  const SelectionProblem p = problem({{10, 0.9}, {12, 0.9}, {7, 0.9}, {3, 0.9}}, {}, 17, 1);
  const Selection s = select_lassos(p);
  EXPECT_TRUE(feasible(p, s));
  EXPECT_TRUE(s.reaches_goal);
  EXPECT_EQ(s.chosen, (std::vector<int>{0, 2}));
  EXPECT_EQ(s.removed, 17U);
  EXPECT_TRUE(s.optimal);
}

TEST(Selection, UnreachableGoalTakesTheLargestTotal) {
  const SelectionProblem p = problem({{10, 0.9}, {12, 0.8}, {7, 0.7}}, {{0, 1}}, 100, 5);
  const Selection s = select_lassos(p);
  EXPECT_TRUE(feasible(p, s));
  EXPECT_FALSE(s.reaches_goal);
  EXPECT_EQ(s.chosen, (std::vector<int>{1, 2}));
  EXPECT_EQ(s.removed, 19U);
  EXPECT_DOUBLE_EQ(s.min_quality, 0.7);
}

TEST(Selection, UnreachableTieOnTotalGoesToQuality) {
  // {0} and {1, 2} both remove 12; {0} has the better minimum quality.
  const SelectionProblem p = problem({{12, 0.8}, {6, 0.9}, {6, 0.5}}, {{0, 1}, {0, 2}}, 50, 0);
  const Selection s = select_lassos(p);
  EXPECT_EQ(s.chosen, (std::vector<int>{0}));
  EXPECT_DOUBLE_EQ(s.min_quality, 0.8);
}

TEST(Selection, HigherQualityReachingSetBeatsABiggerOne) {
  // Both {0} and {1, 2} reach [18, 22]; {1, 2} removes more but its worst lasso is worse.
  const SelectionProblem p = problem({{18, 0.9}, {11, 0.6}, {11, 0.95}}, {}, 20, 2);
  const Selection s = select_lassos(p);
  EXPECT_TRUE(s.reaches_goal);
  EXPECT_EQ(s.chosen, (std::vector<int>{0}));
  EXPECT_DOUBLE_EQ(s.min_quality, 0.9);
}

TEST(Selection, ReachingTheGoalBeatsQuality) {
  // The perfect lasso alone falls short; the goal needs the weaker one.
  const SelectionProblem p = problem({{5, 1.0}, {15, 0.4}}, {}, 20, 0);
  const Selection s = select_lassos(p);
  EXPECT_TRUE(s.reaches_goal);
  EXPECT_EQ(s.chosen, (std::vector<int>{0, 1}));
}

TEST(Selection, NeverExceedsGoalPlusTolerance) {
  // The 30-quad lasso would be the best on every count but removes too much; 9 + 8 falls short
  // of [18, 24].
  const SelectionProblem p = problem({{30, 1.0}, {9, 0.5}, {8, 0.6}}, {}, 21, 3);
  const Selection s = select_lassos(p);
  EXPECT_TRUE(feasible(p, s));
  EXPECT_FALSE(s.reaches_goal);
  EXPECT_EQ(s.chosen, (std::vector<int>{1, 2}));
  EXPECT_EQ(s.removed, 17U);
}

TEST(Selection, ConflictsAreRespected) {
  // 0 and 1 would reach the goal exactly but run alongside each other.
  const SelectionProblem p = problem({{10, 0.9}, {10, 0.9}, {6, 0.5}, {4, 0.4}}, {{0, 1}}, 20, 0);
  const Selection s = select_lassos(p);
  EXPECT_TRUE(feasible(p, s));
  EXPECT_TRUE(s.reaches_goal);
  EXPECT_EQ(s.chosen, (std::vector<int>{0, 2, 3}));
  EXPECT_DOUBLE_EQ(s.min_quality, 0.4);
}

TEST(Selection, LassosBelowMinQualityAreNeverChosen) {
  const SelectionProblem p = problem({{10, 0.29}, {10, 0.9}, {5, 0.3}}, {}, 20, 0, 0.3);
  const Selection s = select_lassos(p);
  EXPECT_TRUE(feasible(p, s));
  EXPECT_FALSE(s.reaches_goal);
  EXPECT_EQ(s.chosen, (std::vector<int>{1, 2}));
  // NaN quality is never good enough.
  const SelectionProblem q = problem({{10, std::nan("")}, {10, 0.9}}, {}, 20, 0, 0.0);
  EXPECT_EQ(select_lassos(q).chosen, (std::vector<int>{1}));
}

TEST(Selection, CliquePicksOneLasso) {
  std::vector<std::pair<std::size_t, double>> c{{5, 0.5}, {9, 0.6}, {7, 0.9}, {9, 0.8}, {3, 0.95}};
  std::vector<std::pair<int, int>> all;
  for (int a = 0; a < 5; ++a)
    for (int b = a + 1; b < 5; ++b) all.emplace_back(a, b);
  // Unreachable: the heaviest, ties to quality.
  Selection s = select_lassos(problem(c, all, 100, 0));
  EXPECT_EQ(s.chosen, (std::vector<int>{3}));
  EXPECT_EQ(s.components, 1U);
  // Reachable by 7 or 9 (window [6, 10]): the best quality among those.
  s = select_lassos(problem(c, all, 8, 2));
  EXPECT_EQ(s.chosen, (std::vector<int>{2}));
}

TEST(Selection, WindowMissedByGranularity) {
  // Multiples of 4 never land on 18: the best is 16, by the better of the two ways.
  const SelectionProblem p = problem({{8, 0.9}, {8, 0.5}, {12, 0.6}, {4, 0.7}}, {{0, 2}}, 18, 1);
  const Selection s = select_lassos(p);
  const Selection e = select_lassos_exhaustive(p);
  EXPECT_TRUE(feasible(p, s));
  EXPECT_FALSE(s.reaches_goal);
  EXPECT_EQ(s.removed, 16U);
  EXPECT_TRUE(same_value(s, e));
  EXPECT_TRUE(s.optimal);
}

TEST(Selection, SelfConflictingAndZeroSizeLassos) {
  // A lasso running alongside itself cannot be pulled; one that removes nothing is never useful.
  const SelectionProblem p = problem({{10, 0.9}, {10, 0.8}, {0, 1.0}}, {{0, 0}, {1, 2}}, 10, 0);
  const Selection s = select_lassos(p);
  EXPECT_EQ(s.chosen, (std::vector<int>{1}));
  EXPECT_TRUE(same_value(s, select_lassos_exhaustive(p)));
}

TEST(Selection, DuplicateConflictsAndComponents) {
  const SelectionProblem p =
      problem({{4, 0.9}, {4, 0.9}, {4, 0.9}, {4, 0.9}, {4, 0.9}}, {{0, 1}, {1, 0}, {0, 1}, {2, 3}}, 12, 0);
  const Selection s = select_lassos(p);
  EXPECT_EQ(s.components, 3U);  // {0, 1}, {2, 3}, {4}
  EXPECT_TRUE(s.reaches_goal);
  EXPECT_TRUE(feasible(p, s));
  EXPECT_EQ(select_lassos_exhaustive(p).components, 3U);
}

TEST(Selection, HugeGoalsAndTolerancesSaturate) {
  const std::size_t big = std::numeric_limits<std::size_t>::max();
  // goal + tolerance would wrap: the capacity saturates, goal - tolerance stops at zero.
  Selection s = select_lassos(problem({{5, 0.9}, {7, 0.8}}, {}, big - 3, big));
  EXPECT_TRUE(s.reaches_goal);
  EXPECT_TRUE(s.chosen.empty());
  // Out of reach by far: everything is taken.
  const SelectionProblem p = problem({{5, 0.9}, {7, 0.8}}, {}, big - 1, 5);
  s = select_lassos(p);
  EXPECT_FALSE(s.reaches_goal);
  EXPECT_EQ(s.removed, 12U);
  EXPECT_TRUE(same_value(s, select_lassos_exhaustive(p)));
}

TEST(Selection, RejectsConflictsOutOfRange) {
  EXPECT_THROW(select_lassos(problem({{4, 0.9}}, {{0, 1}}, 4, 0)), std::invalid_argument);
  EXPECT_THROW(select_lassos(problem({{4, 0.9}}, {{-1, 0}}, 4, 0)), std::invalid_argument);
  EXPECT_THROW(select_lassos_exhaustive(problem({{4, 0.9}}, {{0, 3}}, 4, 0)), std::invalid_argument);
  SelectionProblem big;
  big.candidates.resize(25, {1, 1.0});
  EXPECT_THROW(select_lassos_exhaustive(big), std::invalid_argument);
}

TEST(Selection, CountsInPlaceOfRemovedWeighLikeACopyOfTheProblem) {
  // SelectionOptions::counts: the same problem weighed otherwise gives what a copy of it with
  // those counts as `removed` gives (the set, its total, its quality), and counts of the wrong
  // length are refused.
  std::mt19937 rng(1225);
  std::size_t differ = 0;
  for (int t = 0; t < 300; ++t) {
    const std::size_t n = std::uniform_int_distribution<std::size_t>(1, 16)(rng);
    const SelectionProblem p = random_problem(rng, n);
    std::vector<std::size_t> counts(n);
    for (std::size_t i = 0; i < n; ++i) counts[i] = std::uniform_int_distribution<std::size_t>(0, 12)(rng);
    SelectionProblem copy = p;
    for (std::size_t i = 0; i < n; ++i) copy.candidates[i].removed = counts[i];
    SelectionOptions so;
    so.counts = &counts;
    const Selection s = select_lassos(p, so);
    const Selection c = select_lassos(copy);
    ASSERT_EQ(s.chosen, c.chosen) << "problem " << t << ": " << describe(copy);
    EXPECT_EQ(s.removed, c.removed);
    EXPECT_EQ(s.reaches_goal, c.reaches_goal);
    EXPECT_EQ(s.min_quality, c.min_quality);
    differ += s.chosen != select_lassos(p).chosen ? 1 : 0;
  }
  EXPECT_GT(differ, 30U);  // the counts do change the choice
  const std::vector<std::size_t> short_counts(1, 3);
  SelectionOptions so;
  so.counts = &short_counts;
  EXPECT_THROW(select_lassos(problem({{4, 0.9}, {2, 0.8}}, {}, 4, 0), so), std::invalid_argument);
}

TEST(Selection, ASharedConflictGraphChoosesWhatItsOwnWould) {
  // SelectionOptions::graph: the problem's graph built once (conflict_graph) and shared gives the
  // same sets as a graph of the selection's own, whether every candidate can be chosen (the
  // shared one is used) or some cannot (a lasso alongside itself, one removing nothing, one past
  // goal + tolerance: the selection builds its own).
  std::mt19937 rng(2512);
  std::size_t all_usable = 0;
  for (int t = 0; t < 300; ++t) {
    const std::size_t n = std::uniform_int_distribution<std::size_t>(1, 16)(rng);
    SelectionProblem p = random_problem(rng, n);
    for (LassoCandidate& c : p.candidates) c.quality = std::max(c.quality, p.min_quality);
    if (t % 3 == 1) p.conflicts.emplace_back(0, 0);
    if (t % 3 == 2) p.candidates[n - 1].removed = 0;
    bool usable = t % 3 == 0;
    for (const LassoCandidate& c : p.candidates) usable = usable && c.removed <= p.goal + p.tolerance;
    all_usable += usable ? 1 : 0;
    SelectionOptions so;
    so.graph = conflict_graph(p);
    const Selection shared = select_lassos(p, so);
    const Selection own = select_lassos(p);
    ASSERT_EQ(shared.chosen, own.chosen) << "problem " << t << ": " << describe(p);
    EXPECT_EQ(shared.removed, own.removed);
    EXPECT_EQ(shared.components, own.components);
    // With whole counts too (the pass's second selection shares the graph of its first).
    std::vector<std::size_t> counts(n);
    for (std::size_t i = 0; i < n; ++i) counts[i] = p.candidates[i].removed + i % 2;
    so.counts = &counts;
    SelectionOptions own_counts;
    own_counts.counts = &counts;
    ASSERT_EQ(select_lassos(p, so).chosen, select_lassos(p, own_counts).chosen) << "problem " << t;
  }
  EXPECT_GT(all_usable, 30U);  // the shared graph is used, not only the fall-back
  EXPECT_THROW(conflict_graph(problem({{4, 0.9}}, {{0, 1}}, 4, 0)), std::invalid_argument);
}

TEST(Selection, MatchesExhaustiveOnRandomProblems) {
  std::mt19937 rng(20240531);
  std::size_t reached = 0, unreached = 0, nodes = 0, subsets = 0;
  for (int t = 0; t < 800; ++t) {
    const std::size_t n = std::uniform_int_distribution<std::size_t>(0, 16)(rng);
    const SelectionProblem p = random_problem(rng, n);
    const Selection s = select_lassos(p);
    const Selection e = select_lassos_exhaustive(p);
    ASSERT_TRUE(feasible(p, s)) << "problem " << t << ": " << describe(p);
    ASSERT_TRUE(feasible(p, e)) << "problem " << t << ": " << describe(p);
    ASSERT_TRUE(s.optimal) << "problem " << t;
    ASSERT_TRUE(same_value(s, e)) << "problem " << t << ": " << describe(p);
    EXPECT_EQ(s.components, e.components) << "problem " << t;
    (s.reaches_goal ? reached : unreached) += 1;
    nodes += s.nodes_explored;
    subsets += e.nodes_explored;
  }
  // Both outcomes must be exercised for the comparison to mean anything.
  EXPECT_GT(reached, 100U);
  EXPECT_GT(unreached, 100U);
  std::cout << "[ selection ] 800 random problems: " << reached << " reach the goal, " << unreached
            << " do not; nodes " << nodes << " vs " << subsets << " subsets\n";
}

TEST(Selection, MatchesExhaustiveWithTightWindows) {
  // Tolerance 0 and sizes in multiples: the window is hit only by exact subset sums, the case
  // the quick combination of components misses and the exact search has to decide.
  std::mt19937 rng(77);
  for (int t = 0; t < 300; ++t) {
    const std::size_t n = std::uniform_int_distribution<std::size_t>(1, 14)(rng);
    SelectionProblem p = random_problem(rng, n);
    const std::size_t step = std::uniform_int_distribution<std::size_t>(1, 4)(rng);
    for (LassoCandidate& c : p.candidates) c.removed = step * (1 + c.removed % 7);
    p.tolerance = 0;
    p.goal = std::uniform_int_distribution<std::size_t>(1, 8 * step * n)(rng);
    const Selection s = select_lassos(p);
    const Selection e = select_lassos_exhaustive(p);
    ASSERT_TRUE(feasible(p, s)) << describe(p);
    ASSERT_TRUE(same_value(s, e)) << "problem " << t << ": " << describe(p);
  }
}

TEST(Selection, ExploresFarFewerNodesThanSubsets) {
  std::mt19937 rng(4242);
  const std::size_t subsets = std::size_t{1} << 25;
  for (int t = 0; t < 20; ++t) {
    SelectionProblem p = random_problem(rng, 25);
    // Keep the goal within reach of some sets so that the quality search does real work.
    std::size_t total = 0;
    for (const LassoCandidate& c : p.candidates) total += c.removed;
    p.goal = std::uniform_int_distribution<std::size_t>(total / 10, total / 2)(rng);
    const Selection s = select_lassos(p);
    EXPECT_TRUE(feasible(p, s));
    EXPECT_TRUE(s.optimal);
    EXPECT_LT(s.nodes_explored, subsets / 100) << describe(p);
    std::cout << "[ selection ] 25 candidates, " << p.conflicts.size() << " conflicts: " << s.nodes_explored
              << " nodes (2^25 = " << subsets << "), reaches " << s.reaches_goal << "\n";
  }
}

TEST(Selection, StructuredRingsAtFullSize) {
  const SelectionProblem base = structured_problem(300, 200, 7);
  std::size_t total = 0;
  for (const LassoCandidate& c : base.candidates) total += c.removed;
  std::size_t reached = 0;
  for (const double fraction : {0.02, 0.1, 1.0 / 6.0, 0.3, 0.45, 0.49, 0.6}) {
    for (const double tol : {0.0, 0.01}) {
      SelectionProblem p = base;
      p.goal = static_cast<std::size_t>(fraction * static_cast<double>(total));
      p.tolerance = static_cast<std::size_t>(tol * static_cast<double>(p.goal));
      const auto t0 = std::chrono::steady_clock::now();
      const Selection s = select_lassos(p);
      const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
      EXPECT_TRUE(feasible(p, s));
      EXPECT_TRUE(s.optimal);
      EXPECT_LT(s.nodes_explored, 100'000U);
      // Optimality of the quality, checked as its own claim: with only the lassos better than the
      // result's worst one, the goal must be out of reach (and, when it was out of reach anyway,
      // the total must drop).
      SelectionProblem stricter = p;
      stricter.min_quality = std::nextafter(s.min_quality, 2.0);
      const Selection above = select_lassos(stricter);
      EXPECT_TRUE(above.optimal);
      if (s.reaches_goal) {
        EXPECT_FALSE(above.reaches_goal);
      } else {
        EXPECT_LT(above.removed, s.removed);
      }
      reached += s.reaches_goal ? 1 : 0;
      std::cout << "[ selection ] 300 concentric + 200 small lassos, goal " << p.goal << " +- " << p.tolerance << ": "
                << s.nodes_explored << " nodes, " << ms << " ms, " << s.chosen.size() << " lassos remove " << s.removed
                << ", min quality " << s.min_quality << (s.reaches_goal ? "" : " (goal out of reach)") << "\n";
      ::testing::Test::RecordProperty("nodes_goal_" + std::to_string(p.goal) + "_tol_" + std::to_string(p.tolerance),
                                      std::to_string(s.nodes_explored));
    }
  }
  EXPECT_GE(reached, 6U);
}

TEST(Selection, StructuredRingsAgreeWithExhaustiveWhenSmall) {
  // The same structure, small enough to check every subset.
  for (std::uint32_t seed = 1; seed <= 40; ++seed) {
    SelectionProblem p = structured_problem(8, 8, seed);
    std::mt19937 rng(seed);
    std::size_t total = 0;
    for (const LassoCandidate& c : p.candidates) total += c.removed;
    p.goal = std::uniform_int_distribution<std::size_t>(1, total / 2)(rng);
    p.tolerance = std::uniform_int_distribution<std::size_t>(0, 8)(rng);
    const Selection s = select_lassos(p);
    ASSERT_TRUE(feasible(p, s));
    ASSERT_TRUE(same_value(s, select_lassos_exhaustive(p))) << "seed " << seed << ": " << describe(p);
  }
}

TEST(Selection, BudgetKeepsTheResultFeasible) {
  const SelectionProblem p = structured_problem(300, 200, 11);
  const Selection full = select_lassos(p);
  for (const std::size_t budget : {0U, 1U, 10U, 100U, 1000U}) {
    const Selection s = select_lassos(p, SelectionOptions{budget});
    EXPECT_TRUE(feasible(p, s)) << "budget " << budget;
    EXPECT_LE(s.nodes_explored, budget);
    if (!s.optimal) {
      // Never better than the optimum.
      EXPECT_TRUE(!s.reaches_goal || full.reaches_goal);
      if (s.reaches_goal) {
        EXPECT_LE(s.min_quality, full.min_quality);
      }
    }
  }
  // Random problems under a tiny budget: still feasible, and optimal only when truly so.
  std::mt19937 rng(5);
  for (int t = 0; t < 200; ++t) {
    const SelectionProblem q = random_problem(rng, std::uniform_int_distribution<std::size_t>(1, 16)(rng));
    const Selection s = select_lassos(q, SelectionOptions{3});
    ASSERT_TRUE(feasible(q, s)) << describe(q);
    if (s.optimal) {
      EXPECT_TRUE(same_value(s, select_lassos_exhaustive(q))) << describe(q);
    }
  }
}

TEST(Selection, WorkBudgetKeepsTheResultFeasible) {
  const SelectionProblem p = structured_problem(300, 200, 11);
  const Selection full = select_lassos(p);
  ASSERT_TRUE(full.optimal);
  std::size_t nodes_before = 0;
  for (const std::size_t work : {std::size_t{0}, std::size_t{100}, std::size_t{10'000}, std::size_t{1'000'000}}) {
    SelectionOptions opt;
    opt.max_work = work;
    const Selection s = select_lassos(p, opt);
    EXPECT_TRUE(feasible(p, s)) << "work " << work;
    // More work never explores fewer nodes; a search stopped early is never better than the optimum.
    EXPECT_GE(s.nodes_explored, nodes_before) << "work " << work;
    nodes_before = s.nodes_explored;
    if (!s.optimal) {
      EXPECT_TRUE(!s.reaches_goal || full.reaches_goal);
      if (s.reaches_goal) {
        EXPECT_LE(s.min_quality, full.min_quality);
      }
    } else {
      EXPECT_TRUE(same_value(s, full)) << "work " << work;
    }
  }
  // A large dense problem, where the work budget is what stops the search: fewer nodes for less
  // work, and the result still feasible.
  std::mt19937 rng(7);
  SelectionProblem d;
  std::uniform_int_distribution<std::size_t> size(1, 40);
  std::uniform_real_distribution<double> quality(0.3, 1.0);
  for (int i = 0; i < 2000; ++i) d.candidates.push_back({size(rng), quality(rng)});
  std::uniform_int_distribution<int> any(0, 1999);
  for (int k = 0; k < 12'000; ++k) {
    const int a = any(rng), b = any(rng);
    if (a != b) d.conflicts.emplace_back(a, b);
  }
  d.goal = 8000;
  d.tolerance = 800;
  std::size_t last = 0;
  for (const std::size_t work : {std::size_t{1000}, std::size_t{100'000}, std::size_t{500'000}}) {
    SelectionOptions opt;
    opt.max_nodes = 20'000;
    opt.max_work = work;
    const Selection s = select_lassos(d, opt);
    EXPECT_TRUE(feasible(d, s)) << "work " << work;
    EXPECT_FALSE(s.optimal) << "work " << work;
    EXPECT_GT(s.nodes_explored, last) << "work " << work;
    EXPECT_LT(s.nodes_explored, 20'000U) << "work " << work;
    last = s.nodes_explored;
  }
}

TEST(Selection, Deterministic) {
  std::mt19937 rng(99);
  for (int t = 0; t < 50; ++t) {
    const SelectionProblem p = random_problem(rng, 40);
    const Selection a = select_lassos(p), b = select_lassos(p);
    EXPECT_EQ(a.chosen, b.chosen);
    EXPECT_EQ(a.nodes_explored, b.nodes_explored);
  }
  const SelectionProblem p = structured_problem(300, 200, 3);
  const Selection a = select_lassos(p), b = select_lassos(p);
  EXPECT_EQ(a.chosen, b.chosen);
  EXPECT_EQ(a.nodes_explored, b.nodes_explored);
}
