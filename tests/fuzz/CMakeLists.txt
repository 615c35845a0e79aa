# libFuzzer targets. Configure a separate build with clang and QUADLASSO_BUILD_FUZZERS=ON (the
# library is then instrumented for libFuzzer, AddressSanitizer and UndefinedBehaviorSanitizer);
# workflows/lib/fuzz.sh configures build/fuzz, builds the targets and runs them.
#
# Each target is registered here, once: its source, what it links, its seed corpus
# (tests/fuzz/corpus/NAME) and its dictionary (tests/fuzz/NAME.dict). The list is written to
# fuzz/targets.txt in the build folder, which is where fuzz.sh takes the targets, corpora and
# dictionaries from, so the two cannot disagree.

set(QUADLASSO_FUZZ_MANIFEST "${PROJECT_BINARY_DIR}/fuzz/targets.txt")
set(QUADLASSO_FUZZ_LINES "")

# quadlasso_fuzz_target(NAME [LIBRARIES lib...]): fuzz_NAME from fuzz_NAME.cpp.
function(quadlasso_fuzz_target name)
  cmake_parse_arguments(ARG "" "" "LIBRARIES" ${ARGN})
  set(corpus "${CMAKE_CURRENT_SOURCE_DIR}/corpus/${name}")
  set(dict "${CMAKE_CURRENT_SOURCE_DIR}/${name}.dict")
  if(NOT IS_DIRECTORY "${corpus}")
    message(FATAL_ERROR "fuzz target ${name}: no seed corpus ${corpus}")
  endif()
  if(NOT EXISTS "${dict}")
    set(dict "-")
  endif()
  add_executable(fuzz_${name} fuzz_${name}.cpp)
  target_include_directories(fuzz_${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_libraries(fuzz_${name} PRIVATE quadlasso ${ARG_LIBRARIES})
  target_link_options(fuzz_${name} PRIVATE -fsanitize=fuzzer)
  set_target_properties(fuzz_${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/fuzz)
  quadlasso_warnings(fuzz_${name})
  set(QUADLASSO_FUZZ_LINES "${QUADLASSO_FUZZ_LINES}${name} $<TARGET_FILE:fuzz_${name}> ${corpus} ${dict}\n" PARENT_SCOPE)
endfunction()

# The .msh reader and the conversion to a QuadMesh (small meshes), then validity, quality,
# chords and writing.
quadlasso_fuzz_target(msh)
# The region specification of `coarsen --region`, with elements files.
quadlasso_fuzz_target(region)
# The size-field specification of `coarsen --size-field`: its kind from its form. The function
# lives in quadlasso::gmsh, so the target links Gmsh, but never calls it.
quadlasso_fuzz_target(size_field LIBRARIES quadlasso_gmsh Gmsh::gmsh)
# The coarsening log reader, and restoring with the logs it accepts.
quadlasso_fuzz_target(qlog)
target_compile_definitions(fuzz_qlog PRIVATE QUADLASSO_FUZZ_DATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}/data")

# One line a target: NAME EXECUTABLE CORPUS DICTIONARY ("-" for none).
file(GENERATE OUTPUT "${QUADLASSO_FUZZ_MANIFEST}" CONTENT "${QUADLASSO_FUZZ_LINES}")
