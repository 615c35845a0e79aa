// Candidate lassos (paper, section 4.3): concentric lassos peeled from the region's border and
// small rings on a lattice, for the right half of the mesh. items_per_second: region quads per second.

#include <benchmark/benchmark.h>

#include "bench_meshes.h"

using namespace quadlasso;

namespace {

void BM_CandidateLassos(benchmark::State& state, bool frontal) {
  const QuadMesh& m = bench::mesh_for(frontal, state.range(0));
  const Region region = bench::right_half(m);
  std::size_t lassos = 0, quads = 0;
  for (auto _ : state) {
    const std::vector<Lasso> ls = bench::candidates(m, region);
    lassos = ls.size();
    quads = bench::total_quads(ls);
    benchmark::DoNotOptimize(ls.data());
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations()) * static_cast<std::int64_t>(region.count()));
  state.counters["region"] = static_cast<double>(region.count());
  state.counters["lassos"] = static_cast<double>(lassos);
  state.counters["lasso_quads"] = static_cast<double>(quads);
}
BENCHMARK_CAPTURE(BM_CandidateLassos, structured, false)->RangeMultiplier(2)->Range(64, 1024)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_CandidateLassos, frontal, true)->DenseRange(0, 2)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
