// Chord extraction (paper, section 2) over a whole mesh: every quad is walked twice.
// items_per_second: quads per second.

#include <benchmark/benchmark.h>

#include "bench_meshes.h"
#include "quadlasso/dual/chords.h"

using namespace quadlasso;

namespace {

void BM_ExtractChords(benchmark::State& state, bool frontal) {
  const QuadMesh& m = bench::mesh_for(frontal, state.range(0));
  std::size_t chords = 0;
  for (auto _ : state) {
    const ChordSet cs = extract_chords(m);
    chords = cs.chords.size();
    benchmark::DoNotOptimize(cs.chord_of.data());
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations()) * static_cast<std::int64_t>(m.n_quads()));
  state.counters["quads"] = static_cast<double>(m.n_quads());
  state.counters["chords"] = static_cast<double>(chords);
}
// Structured: N x N quads, N = 128 .. 2048 (16k to 4.2M quads). Frontal: plate-hole at size factors 1, 0.5, 0.25.
BENCHMARK_CAPTURE(BM_ExtractChords, structured, false)->RangeMultiplier(2)->Range(128, 2048)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_ExtractChords, frontal, true)->DenseRange(0, 2)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
