find_package(GTest REQUIRED)
include(GoogleTest)

# Unit tests: tiny meshes built in code, no files.
add_executable(quadlasso_unit_tests
  unit/mesh_builders.cpp
  unit/test_quad_mesh.cpp
  unit/test_quality.cpp
  unit/test_validity.cpp
  unit/test_classify.cpp
  unit/test_chords.cpp
  unit/test_ops.cpp
  unit/test_journal.cpp
  unit/test_selection.cpp
  unit/test_smooth.cpp
  unit/test_svg.cpp
  unit/test_msh_io.cpp
  unit/test_msh_views.cpp
  unit/test_msh_periodic.cpp
  unit/test_qlog.cpp
  unit/test_region_restore.cpp
  unit/test_fields.cpp
  unit/test_engine.cpp
  unit/test_curved.cpp
  unit/test_corner_ops.cpp
  unit/test_fallbacks.cpp
)
target_include_directories(quadlasso_unit_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(quadlasso_unit_tests PRIVATE quadlasso GTest::gtest_main)
quadlasso_warnings(quadlasso_unit_tests)
gtest_discover_tests(quadlasso_unit_tests DISCOVERY_TIMEOUT 60)

# Integration tests: the geo/ models through Gmsh and the command line.
add_executable(quadlasso_integration_tests
  integration/support.cpp
  integration/test_models.cpp
  integration/test_cli_errors.cpp
  integration/test_size_field.cpp
  integration/reliability_support.cpp
  integration/test_bad_input.cpp
  integration/test_faults.cpp
  integration/invariants.cpp
  integration/test_coarsen.cpp
  integration/test_paved_disks.cpp
  integration/test_restore.cpp
  integration/test_region_restore.cpp
  integration/test_fields.cpp
  integration/workflow_support.cpp
  integration/test_workflows.cpp
  integration/test_quality_view.cpp
  integration/test_views.cpp
  integration/test_embedded_periodic.cpp
  integration/test_curved.cpp
  integration/test_terminal.cpp
  integration/test_gmsh_model.cpp
)
target_include_directories(quadlasso_integration_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(quadlasso_integration_tests PRIVATE quadlasso quadlasso_gmsh Gmsh::gmsh GTest::gtest_main)
target_compile_definitions(quadlasso_integration_tests PRIVATE
  QUADLASSO_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  QUADLASSO_CLI="$<TARGET_FILE:quadlasso_cli>")
add_dependencies(quadlasso_integration_tests quadlasso_cli)
# The model sweeps list geo/*.geo when the tests are discovered (after linking): a model added,
# removed or changed re-runs the configuration and relinks, so that ctest's list follows geo/.
file(GLOB quadlasso_geo_models CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/geo/*.geo)
set_property(TARGET quadlasso_integration_tests APPEND PROPERTY LINK_DEPENDS ${quadlasso_geo_models})
quadlasso_warnings(quadlasso_integration_tests)
gtest_discover_tests(quadlasso_integration_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)

# A library user: install into a fresh prefix, build tests/consumer against it, coarsen in memory.
add_test(NAME consumer.install_and_build
  COMMAND ${CMAKE_COMMAND} -DBUILD_DIR=${PROJECT_BINARY_DIR} -DSOURCE_DIR=${PROJECT_SOURCE_DIR}
          -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/consumer -DCONFIG=$<CONFIG>
          -DPYTHON=$<$<BOOL:${QUADLASSO_BUILD_PYTHON}>:${QUADLASSO_PYTHON}>
          -P ${CMAKE_CURRENT_SOURCE_DIR}/consumer/run.cmake)
set_tests_properties(consumer.install_and_build PROPERTIES TIMEOUT 600)

# The Python module: pytest on the system's Python (python3-pytest), one ctest per test file.
if(QUADLASSO_BUILD_PYTHON)
  foreach(part gmsh_model mesh workflow)
    add_test(NAME python.${part}
      COMMAND ${QUADLASSO_PYTHON} -m pytest -q ${CMAKE_CURRENT_SOURCE_DIR}/python/test_${part}.py)
    set_tests_properties(python.${part} PROPERTIES TIMEOUT 300
      ENVIRONMENT "PYTHONDONTWRITEBYTECODE=1;QUADLASSO_PYTHON_DIR=${PROJECT_BINARY_DIR}/python;QUADLASSO_SOURCE_DIR=${PROJECT_SOURCE_DIR};QUADLASSO_CLI=$<TARGET_FILE:quadlasso_cli>")
  endforeach()
endif()
