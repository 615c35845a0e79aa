# The Python module `quadlasso` (pybind11), for the system's Python 3: the one Debian's
# python3-gmsh serves. It links the same libgmsh shared library as python3-gmsh loads, so a
# script's `import gmsh` and the module work on one Gmsh state.
set(PYBIND11_FINDPYTHON ON)
find_package(pybind11 2.6 CONFIG REQUIRED)

pybind11_add_module(quadlasso_python MODULE quadlasso_module.cpp)
set_target_properties(quadlasso_python PROPERTIES
  OUTPUT_NAME quadlasso
  LIBRARY_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/python)
target_link_libraries(quadlasso_python PRIVATE quadlasso quadlasso_gmsh)
target_compile_definitions(quadlasso_python PRIVATE QUADLASSO_VERSION="${PROJECT_VERSION}")
quadlasso_warnings(quadlasso_python)
# GCC 12 sees a "potential null pointer dereference" inside pybind11's own class.h (clear_patients)
# once inlined into the module: not in this project's code.
target_compile_options(quadlasso_python PRIVATE $<$<CXX_COMPILER_ID:GNU>:-Wno-null-dereference>)

# Where `cmake --install` puts it: a folder of the prefix that Debian's Python searches
# (/usr/local/lib/python3.N/dist-packages for the default prefix, /usr/lib/python3.N/dist-packages
# for /usr). Not CMAKE_INSTALL_LIBDIR: for /usr that is lib/<multiarch>, which Python does not search.
set(QUADLASSO_PYTHON_INSTALL_DIR "lib/python${Python_VERSION_MAJOR}.${Python_VERSION_MINOR}/dist-packages"
  CACHE STRING "Install folder of the Python module, relative to the prefix")
install(TARGETS quadlasso_python LIBRARY DESTINATION ${QUADLASSO_PYTHON_INSTALL_DIR})
