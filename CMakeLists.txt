cmake_minimum_required(VERSION 3.21)
project(quadlasso VERSION 0.1.0 DESCRIPTION "Local coarsening of conformal all-quadrilateral meshes" LANGUAGES CXX)

option(QUADLASSO_BUILD_TESTS "Build the test suite" ON)
option(QUADLASSO_BUILD_BENCH "Build the benchmarks" OFF)
option(QUADLASSO_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(QUADLASSO_BUILD_FUZZERS "Build the libFuzzer targets (needs clang)" OFF)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)

include(GNUInstallDirs)
include(cmake/QuadlassoDependencies.cmake)
include(cmake/QuadlassoWarnings.cmake)

add_subdirectory(src)

if(QUADLASSO_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(QUADLASSO_BUILD_BENCH)
  add_subdirectory(tests/bench)
endif()
if(QUADLASSO_BUILD_FUZZERS)
  add_subdirectory(tests/fuzz)
endif()

include(cmake/QuadlassoInstall.cmake)
