// Local smoothing (smooth/smooth.h) of the interior nodes of the right half after a
// deterministic random jitter (up to 0.15 times the node's shortest edge along x and along y), six sweeps as the driver
// runs it; the moves are undone outside the timed part. items_per_second: nodes per second.

#include <benchmark/benchmark.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <random>
#include <vector>

#include "bench_meshes.h"
#include "quadlasso/core/geometry.h"
#include "quadlasso/smooth/smooth.h"

using namespace quadlasso;

namespace {

void BM_Smooth(benchmark::State& state, bool frontal) {
  QuadMesh m = bench::mesh_for(frontal, state.range(0));
  const Region region = bench::right_half(m);
  // Interior nodes of region quads, in index order, each moved by up to 0.15 times its shortest
  // edge along x and along y (small enough that no quad inverts).
  std::vector<std::uint8_t> seen(m.node_capacity(), 0);
  std::vector<Node> free;
  for (std::size_t i = 0; i < region.in.size(); ++i)
    if (region.in[i])
      for (int k = 0; k < 4; ++k) {
        const Node v = m.corner(Quad(static_cast<std::uint32_t>(i)), k);
        if (!seen[v.idx()] && m.classification(v).dim == GeomDim::surface && !m.is_boundary(v)) free.push_back(v);
        seen[v.idx()] = 1;
      }
  std::sort(free.begin(), free.end(), [](Node a, Node b) { return a.idx() < b.idx(); });
  std::mt19937 rng(12345);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  std::vector<Node> nb;
  for (Node v : free) {
    m.neighbours(v, nb);
    double h = 1e300;
    for (Node w : nb) h = std::min(h, (m.position(w) - m.position(v)).norm());
    m.raw_set_position(v, m.position(v) + 0.15 * h * Vec3(unit(rng), unit(rng), 0.0));
  }
  const PolylineGeometry geometry(m);
  Journal j(m);
  SmoothOptions so;
  so.iterations = 6;
  std::size_t moves = 0;
  double min_after = 0;
  for (auto _ : state) {
    const std::size_t mark = j.mark();
    const SmoothReport r = smooth_nodes(j, free, &geometry, so);
    state.PauseTiming();
    moves += r.moves;
    min_after = r.min_after;
    j.undo_to(mark);
    state.ResumeTiming();
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations()) * static_cast<std::int64_t>(free.size()));
  state.counters["nodes"] = static_cast<double>(free.size());
  state.counters["moves"] = benchmark::Counter(static_cast<double>(moves), benchmark::Counter::kAvgIterations);
  state.counters["min_sj_after"] = min_after;
}
BENCHMARK_CAPTURE(BM_Smooth, structured, false)->RangeMultiplier(2)->Range(64, 1024)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_Smooth, frontal, true)->DenseRange(0, 2)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
