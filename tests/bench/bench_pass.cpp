// One whole pass of the coarsening driver (coarsen/coarsen.h) on the right half of the mesh,
// ratio 0.5: candidates, projection with corner operations and trial pulls, selection, the
// pulls, smoothing. The mesh is copied outside the timed part. The pass's own phase times are
// reported as counters (seconds per pass), with region_quads_per_s: region quads over the pass
// time, the measure of the target "1M region quads per second per pass".

#include <benchmark/benchmark.h>

#include <cstdint>

#include "bench_meshes.h"
#include "quadlasso/coarsen/coarsen.h"

using namespace quadlasso;

namespace {

void BM_CoarsenPass(benchmark::State& state, bool frontal) {
  const QuadMesh& original = bench::mesh_for(frontal, state.range(0));
  const Region region = bench::right_half(original);
  CoarsenOptions opt;
  opt.max_passes = 1;
  double candidates = 0, projection = 0, selection = 0, pull = 0, smooth = 0, total = 0;
  std::size_t removed = 0, lassos = 0, bb_nodes = 0;
  for (auto _ : state) {
    state.PauseTiming();
    QuadMesh m = original;
    state.ResumeTiming();
    const CoarsenReport r = coarsen(m, region, opt);
    state.PauseTiming();
    total += r.seconds;
    removed += r.removed;
    for (const PassReport& p : r.passes) {
      candidates += p.seconds_candidates;
      projection += p.seconds_projection;
      selection += p.seconds_selection;
      pull += p.seconds_pull;
      smooth += p.seconds_smooth;
      lassos += p.candidates;
      bb_nodes += p.bb_nodes;
    }
    state.ResumeTiming();
  }
  const auto avg = [](double v) { return benchmark::Counter(v, benchmark::Counter::kAvgIterations); };
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations()) * static_cast<std::int64_t>(region.count()));
  state.counters["region"] = static_cast<double>(region.count());
  state.counters["removed"] = avg(static_cast<double>(removed));
  state.counters["lassos"] = avg(static_cast<double>(lassos));
  state.counters["bb_nodes"] = avg(static_cast<double>(bb_nodes));
  state.counters["s_candidates"] = avg(candidates);
  state.counters["s_projection"] = avg(projection);
  state.counters["s_selection"] = avg(selection);
  state.counters["s_pull"] = avg(pull);
  state.counters["s_smooth"] = avg(smooth);
  state.counters["region_quads_per_s"] = total > 0 ? static_cast<double>(region.count()) * static_cast<double>(state.iterations()) / total : 0;
}
BENCHMARK_CAPTURE(BM_CoarsenPass, structured, false)->RangeMultiplier(2)->Range(64, 512)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_CoarsenPass, frontal, true)->DenseRange(0, 2)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
