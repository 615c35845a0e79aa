# Google Benchmark micro-benchmarks (preset `bench`, QUADLASSO_BUILD_BENCH=ON). They measure and
# never pass or fail: none is registered with ctest. Run them from build/bench/bin; the
# end-to-end comparison with Gmsh is workflows/bench.
find_package(benchmark REQUIRED)

# Meshes for the benchmarks: structured grids built in code, frontal meshes of geo/ models.
# The grids are the unit tests' builder (tests/unit/mesh_builders.h) scaled to the unit square.
add_library(quadlasso_bench_meshes STATIC bench_meshes.cpp ../unit/mesh_builders.cpp)
target_include_directories(quadlasso_bench_meshes PUBLIC ${CMAKE_CURRENT_SOURCE_DIR} ${PROJECT_SOURCE_DIR}/tests)
target_link_libraries(quadlasso_bench_meshes PUBLIC quadlasso quadlasso_gmsh)
target_compile_definitions(quadlasso_bench_meshes PRIVATE QUADLASSO_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
quadlasso_warnings(quadlasso_bench_meshes)

function(quadlasso_benchmark name)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE quadlasso_bench_meshes benchmark::benchmark)
  set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
  quadlasso_warnings(${name})
endfunction()

quadlasso_benchmark(quadlasso_bench_chords bench_chords.cpp)
quadlasso_benchmark(quadlasso_bench_lassos bench_lassos.cpp)
quadlasso_benchmark(quadlasso_bench_projection bench_projection.cpp)
quadlasso_benchmark(quadlasso_bench_selection bench_selection.cpp)
quadlasso_benchmark(quadlasso_bench_pull bench_pull.cpp)
quadlasso_benchmark(quadlasso_bench_smooth bench_smooth.cpp)
quadlasso_benchmark(quadlasso_bench_pass bench_pass.cpp)

# A measuring aid for workflows/bench (not a benchmark): quads of one mesh unchanged in another.
add_executable(quadlasso_bench_unchanged unchanged_quads.cpp)
target_link_libraries(quadlasso_bench_unchanged PRIVATE quadlasso)
set_target_properties(quadlasso_bench_unchanged PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
quadlasso_warnings(quadlasso_bench_unchanged)
