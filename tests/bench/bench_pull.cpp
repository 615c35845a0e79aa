// Pull + stitch (paper, section 4.1) of lassos of the right half, each pull committed and then
// undone outside the timed part: the concentric lasso along the region's border, and the largest
// lattice of small rings pulled together as one stitch. Both include the pull's own local
// smoothing of the stitched nodes. items_per_second: quads removed per second.

#include <benchmark/benchmark.h>

#include <cstdint>
#include <map>
#include <vector>

#include "bench_meshes.h"
#include "quadlasso/coarsen/pull.h"
#include "quadlasso/core/geometry.h"

using namespace quadlasso;

namespace {

void run(benchmark::State& state, Journal& j, const std::vector<LassoPlan>& plans, const Geometry& geometry) {
  std::vector<const LassoPlan*> ptrs;
  for (const LassoPlan& p : plans) ptrs.push_back(&p);
  std::size_t removed = 0, refused = 0;
  for (auto _ : state) {
    const std::size_t mark = j.mark();
    const PullOutcome out = ptrs.size() == 1 ? pull_lasso(j, *ptrs[0], &geometry) : pull_lassos(j, ptrs, &geometry);
    state.PauseTiming();
    removed += out.removed;
    refused += out.ok ? 0 : 1;
    j.undo_to(mark);
    state.ResumeTiming();
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(removed));
  state.counters["lassos"] = static_cast<double>(plans.size());
  state.counters["removed"] = benchmark::Counter(static_cast<double>(removed), benchmark::Counter::kAvgIterations);
  state.counters["refused"] = benchmark::Counter(static_cast<double>(refused), benchmark::Counter::kAvgIterations);
}

// The outermost concentric lasso of the region ("concentric 0").
void BM_PullConcentric(benchmark::State& state, bool frontal) {
  QuadMesh m = bench::mesh_for(frontal, state.range(0));
  const Region region = bench::right_half(m);
  const PolylineGeometry geometry(m);
  Journal j(m);
  std::vector<LassoPlan> plans;
  for (const Lasso& l : bench::candidates(m, region))
    if (l.origin.is_border()) {
      plans.push_back(plan_lasso(j, l, &geometry, PlanOptions{}));
      break;
    }
  if (plans.empty() || !plans[0].projection.legal) {
    state.SkipWithError("no legal concentric lasso");
    return;
  }
  run(state, j, plans, geometry);
}
BENCHMARK_CAPTURE(BM_PullConcentric, structured, false)->RangeMultiplier(2)->Range(64, 2048)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_PullConcentric, frontal, true)->DenseRange(0, 2)->Unit(benchmark::kMillisecond);

// The family of small rings with the most legal members, pulled together.
void BM_PullLattice(benchmark::State& state, bool frontal) {
  QuadMesh m = bench::mesh_for(frontal, state.range(0));
  const Region region = bench::right_half(m);
  const PolylineGeometry geometry(m);
  Journal j(m);
  std::map<int, std::vector<LassoPlan>> families;
  for (const Lasso& l : bench::candidates(m, region)) {
    if (l.family < 0) continue;
    LassoPlan p = plan_lasso(j, l, &geometry, PlanOptions{});
    if (p.projection.legal && p.ops.empty()) families[l.family].push_back(std::move(p));
  }
  const std::vector<LassoPlan>* best = nullptr;
  for (const auto& [family, plans] : families)
    if (!best || plans.size() > best->size()) best = &plans;
  if (!best || best->size() < 2) {
    state.SkipWithError("no lattice of small rings");
    return;
  }
  run(state, j, *best, geometry);
}
BENCHMARK_CAPTURE(BM_PullLattice, structured, false)->RangeMultiplier(2)->Range(64, 512)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_PullLattice, frontal, true)->DenseRange(0, 2)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
