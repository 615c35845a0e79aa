# The ctest "consumer.install_and_build": installs the build tree into a fresh prefix with
# `cmake --install`, configures and builds tests/consumer against that prefix alone, and runs it.
#   cmake -DBUILD_DIR=... -DSOURCE_DIR=... -DWORK_DIR=... [-DCONFIG=...] -P run.cmake
foreach(var BUILD_DIR SOURCE_DIR WORK_DIR)
  if(NOT DEFINED ${var})
    message(FATAL_ERROR "run.cmake needs -D${var}=...")
  endif()
endforeach()

function(run what)
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "${what} failed (${rc}):\n${out}\n${err}")
  endif()
  set(last_output "${out}" PARENT_SCOPE)
endfunction()

set(prefix "${WORK_DIR}/prefix")
file(REMOVE_RECURSE "${WORK_DIR}")
set(config_args)
if(CONFIG)
  set(config_args --config "${CONFIG}")
endif()
run("cmake --install" "${CMAKE_COMMAND}" --install "${BUILD_DIR}" --prefix "${prefix}" ${config_args})

# What a library user gets: the headers, the libraries, the package files.
foreach(f include/quadlasso/coarsen/coarsen.h include/quadlasso/io/msh_convert.h include/quadlasso/core/quad_mesh.h
          bin/quadlasso)
  if(NOT EXISTS "${prefix}/${f}")
    message(FATAL_ERROR "cmake --install did not install ${f}")
  endif()
endforeach()
# The library folder is lib/ or lib/<multiarch>/, as GNUInstallDirs chose at configure time.
foreach(pattern libquadlasso.a libquadlasso_gmsh.a quadlassoConfig.cmake quadlassoConfigVersion.cmake quadlassoTargets.cmake)
  file(GLOB_RECURSE found "${prefix}/lib*/${pattern}")
  if(NOT found)
    message(FATAL_ERROR "cmake --install did not install ${pattern}")
  endif()
endforeach()

# Only the prefix: no package registry, no other quadlasso the machine may have.
run("configuring the consumer" "${CMAKE_COMMAND}" -S "${SOURCE_DIR}/tests/consumer" -B "${WORK_DIR}/build"
    "-DCMAKE_PREFIX_PATH=${prefix}" -DCMAKE_BUILD_TYPE=Release
    -DCMAKE_FIND_USE_PACKAGE_REGISTRY=OFF -DCMAKE_FIND_USE_SYSTEM_PACKAGE_REGISTRY=OFF)
string(FIND "${last_output}" "from ${prefix}/" at)
if(at EQUAL -1)
  message(FATAL_ERROR "the consumer did not find quadlasso in ${prefix}:\n${last_output}")
endif()
# The consumer must compile against the installed headers, not the source tree.
# (Makefile generators keep the flags in flags.make.)
set(flags_file "${WORK_DIR}/build/CMakeFiles/coarsen_in_memory.dir/flags.make")
if(EXISTS "${flags_file}")
  file(READ "${flags_file}" flags)
  string(FIND "${flags}" "${SOURCE_DIR}/src" leak)
  if(NOT leak EQUAL -1)
    message(FATAL_ERROR "the consumer's include path names the source tree:\n${flags}")
  endif()
endif()
run("building the consumer" "${CMAKE_COMMAND}" --build "${WORK_DIR}/build")
run("running the consumer" "${WORK_DIR}/build/coarsen_in_memory")
message(STATUS "${last_output}")

# The Python module, when it was built: installed where the prefix's Python finds it, and
# importable from there alone.
if(PYTHON)
  file(GLOB_RECURSE module "${prefix}/lib*/python3*/dist-packages/quadlasso.*.so")
  if(NOT module)
    message(FATAL_ERROR "cmake --install did not install the Python module")
  endif()
  get_filename_component(module_dir "${module}" DIRECTORY)
  execute_process(COMMAND ${CMAKE_COMMAND} -E env "PYTHONPATH=${module_dir}" PYTHONDONTWRITEBYTECODE=1
                  "${PYTHON}" -c "import quadlasso, numpy; m = quadlasso.Mesh(numpy.array([[0,0,0],[1,0,0],[1,1,0],[0,1,0]]), [[0,1,2,3]]); print(quadlasso.__file__, m.quality()['quads'])"
                  RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(NOT rc EQUAL 0 OR NOT out MATCHES "^${module_dir}/quadlasso[^ ]* 1")
    message(FATAL_ERROR "the installed Python module does not work (${rc}):\n${out}\n${err}")
  endif()
  message(STATUS "Python module: ${out}")
endif()
