# A solver's preprocessing step as a project of its own: it finds the installed quadlasso package
# and coarsens a mesh it builds in memory, through the C++ API alone (no files).
#   cmake -S tests/consumer -B BUILD -DCMAKE_PREFIX_PATH=PREFIX && cmake --build BUILD
# tests/consumer/run.cmake does this against a fresh install (the ctest "consumer.install_and_build").
cmake_minimum_required(VERSION 3.21)
project(quadlasso_consumer LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)

find_package(quadlasso 0.1 REQUIRED)
message(STATUS "quadlasso ${quadlasso_VERSION} from ${quadlasso_DIR}")

add_executable(coarsen_in_memory coarsen_in_memory.cpp)
target_link_libraries(coarsen_in_memory PRIVATE quadlasso::quadlasso)
if(CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
  target_compile_options(coarsen_in_memory PRIVATE -Wall -Wextra -Wpedantic -Werror)
endif()
