// What a pass does for every candidate lasso of the right half before choosing (paper, sections
// 4.2 and 4.3): the projected quality of its pull, its corner quality operations (each tried
// through the journal and rolled back), and the trial pull the driver makes to learn exactly what
// the pull gives (pull, stitch, smoothing, undo). items_per_second: lasso quads per second.

#include <benchmark/benchmark.h>

#include <cstdint>
#include <vector>

#include "bench_meshes.h"
#include "quadlasso/coarsen/corner_ops.h"
#include "quadlasso/coarsen/projection.h"
#include "quadlasso/coarsen/pull.h"
#include "quadlasso/core/geometry.h"

using namespace quadlasso;

namespace {

void finish(benchmark::State& state, const Region& region, const std::vector<Lasso>& lassos) {
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations()) * static_cast<std::int64_t>(bench::total_quads(lassos)));
  state.counters["region"] = static_cast<double>(region.count());
  state.counters["lassos"] = static_cast<double>(lassos.size());
}

// Nodes of region quads may move (as in the driver).
std::vector<std::uint8_t> movable_nodes(const QuadMesh& m, const Region& r) {
  std::vector<std::uint8_t> mv(m.node_capacity(), 0);
  for (std::size_t i = 0; i < r.in.size(); ++i)
    if (r.in[i])
      for (int k = 0; k < 4; ++k) mv[m.corner(Quad(static_cast<std::uint32_t>(i)), k).idx()] = 1;
  return mv;
}

// project_pull alone: the simulated stitch and relaxation, measured quads.
void BM_ProjectPull(benchmark::State& state, bool frontal) {
  const QuadMesh& m = bench::mesh_for(frontal, state.range(0));
  const Region region = bench::right_half(m);
  const std::vector<Lasso> lassos = bench::candidates(m, region);
  const PolylineGeometry geometry(m);
  std::size_t legal = 0;
  for (auto _ : state) {
    legal = 0;
    for (const Lasso& l : lassos) {
      const Projection p = project_pull(m, l.quads, l.joins(m), &geometry);
      legal += p.legal ? 1 : 0;
      benchmark::DoNotOptimize(p.min_quality);
    }
  }
  finish(state, region, lassos);
  state.counters["legal"] = static_cast<double>(legal);
}
BENCHMARK_CAPTURE(BM_ProjectPull, structured, false)->RangeMultiplier(2)->Range(64, 512)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_ProjectPull, frontal, true)->DenseRange(0, 2)->Unit(benchmark::kMillisecond);

// plan_lasso: the projection plus the corner quality operations where it falls short.
void BM_PlanLasso(benchmark::State& state, bool frontal) {
  QuadMesh m = bench::mesh_for(frontal, state.range(0));
  const Region region = bench::right_half(m);
  const std::vector<Lasso> lassos = bench::candidates(m, region);
  const PolylineGeometry geometry(m);
  Journal j(m);
  const PlanOptions po;
  std::size_t with_ops = 0;
  for (auto _ : state) {
    with_ops = 0;
    for (const Lasso& l : lassos) {
      const LassoPlan p = plan_lasso(j, l, &geometry, po);
      with_ops += p.ops.empty() ? 0 : 1;
      benchmark::DoNotOptimize(p.projection.min_quality);
    }
  }
  finish(state, region, lassos);
  state.counters["with_ops"] = static_cast<double>(with_ops);
}
BENCHMARK_CAPTURE(BM_PlanLasso, structured, false)->RangeMultiplier(2)->Range(64, 512)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_PlanLasso, frontal, true)->DenseRange(0, 2)->Unit(benchmark::kMillisecond);

// try_pull of every legal plan: the pull done for real (corner operations, stitch, valence
// repair, local smoothing) and undone through the journal.
void BM_TryPull(benchmark::State& state, bool frontal) {
  QuadMesh m = bench::mesh_for(frontal, state.range(0));
  const Region region = bench::right_half(m);
  const std::vector<Lasso> lassos = bench::candidates(m, region);
  const PolylineGeometry geometry(m);
  Journal j(m);
  const std::vector<std::uint8_t> movable = movable_nodes(m, region);
  PullOptions pull_opt;
  pull_opt.movable = &movable;
  std::vector<LassoPlan> plans;
  std::vector<Lasso> tried;
  for (const Lasso& l : lassos) {
    LassoPlan p = plan_lasso(j, l, &geometry, PlanOptions{});
    if (!p.projection.legal) continue;
    plans.push_back(std::move(p));
    tried.push_back(l);
  }
  std::size_t ok = 0;
  for (auto _ : state) {
    ok = 0;
    for (const LassoPlan& p : plans) {
      const PullOutcome out = try_pull(j, p, &geometry, pull_opt);
      ok += out.ok ? 1 : 0;
      benchmark::DoNotOptimize(out.min_quality);
    }
  }
  finish(state, region, tried);
  state.counters["ok"] = static_cast<double>(ok);
}
BENCHMARK_CAPTURE(BM_TryPull, structured, false)->RangeMultiplier(2)->Range(64, 512)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_TryPull, frontal, true)->DenseRange(0, 2)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
