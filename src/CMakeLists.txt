# quadlasso::quadlasso — the algorithm and the file formats; no Gmsh dependency.
add_library(quadlasso
  quadlasso/core/quad_mesh.cpp
  quadlasso/core/quality.cpp
  quadlasso/core/validity.cpp
  quadlasso/core/classify.cpp
  quadlasso/core/geometry.cpp
  quadlasso/core/surface_shape.cpp
  quadlasso/dual/chords.cpp
  quadlasso/fields/transfer.cpp
  quadlasso/history/journal.cpp
  quadlasso/history/qlog.cpp
  quadlasso/history/tag_state.cpp
  quadlasso/history/region_restore.cpp
  quadlasso/ops/collapse.cpp
  quadlasso/ops/pull_chord.cpp
  quadlasso/ops/doublet.cpp
  quadlasso/ops/face_close.cpp
  quadlasso/ops/edge_swap.cpp
  quadlasso/ops/face_open.cpp
  quadlasso/ops/corner_template.cpp
  quadlasso/coarsen/selection.cpp
  quadlasso/coarsen/region.cpp
  quadlasso/coarsen/lasso.cpp
  quadlasso/coarsen/projection.cpp
  quadlasso/coarsen/corner_ops.cpp
  quadlasso/coarsen/pull.cpp
  quadlasso/coarsen/patch.cpp
  quadlasso/coarsen/coarsen.cpp
  quadlasso/smooth/smooth.cpp
  quadlasso/io/atomic_file.cpp
  quadlasso/io/msh_model.cpp
  quadlasso/io/msh_reader.cpp
  quadlasso/io/msh_writer.cpp
  quadlasso/io/msh_convert.cpp
  quadlasso/report/svg.cpp
  quadlasso/run/coarsen_run.cpp
  quadlasso/run/report_json.cpp
)
add_library(quadlasso::quadlasso ALIAS quadlasso)
target_include_directories(quadlasso PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(quadlasso PUBLIC Eigen3::Eigen fmt::fmt nlohmann_json::nlohmann_json Threads::Threads)
quadlasso_warnings(quadlasso)

# quadlasso::gmsh — the only code that includes gmsh.h: meshing, exact geometry, size fields.
add_library(quadlasso_gmsh
  quadlasso/gmsh/gmsh_session.cpp
  quadlasso/gmsh/mesher.cpp
  quadlasso/gmsh/gmsh_geometry.cpp
  quadlasso/gmsh/size_field.cpp
  quadlasso/gmsh/gmsh_model.cpp
  quadlasso/gmsh/model_run.cpp
)
add_library(quadlasso::gmsh ALIAS quadlasso_gmsh)
set_target_properties(quadlasso_gmsh PROPERTIES EXPORT_NAME gmsh)
target_include_directories(quadlasso_gmsh PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(quadlasso_gmsh PUBLIC quadlasso PRIVATE Gmsh::gmsh)
quadlasso_warnings(quadlasso_gmsh)

# The command-line tool.
add_executable(quadlasso_cli
  cli/main.cpp
  cli/common.cpp
  cli/cmd_mesh.cpp
  cli/cmd_quality.cpp
  cli/cmd_check.cpp
  cli/cmd_chords.cpp
  cli/cmd_coarsen.cpp
  cli/cmd_render.cpp
  cli/cmd_restore.cpp
)
set_target_properties(quadlasso_cli PROPERTIES OUTPUT_NAME quadlasso RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
target_link_libraries(quadlasso_cli PRIVATE quadlasso quadlasso_gmsh CLI11::CLI11)
quadlasso_warnings(quadlasso_cli)
