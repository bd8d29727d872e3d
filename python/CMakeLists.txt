# The Python module soadyn (pybind11 + numpy from Debian). Built into
# <build>/python/soadyn so that PYTHONPATH=<build>/python imports it from the
# build tree; installed into the interpreter's site-packages path.
if(NOT DEFINED Python_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python_EXECUTABLE /usr/bin/python3)  # Debian's, which has numpy
endif()
set(PYBIND11_FINDPYTHON ON)
find_package(Python COMPONENTS Interpreter Development.Module)
find_package(pybind11 CONFIG)
if(NOT pybind11_FOUND OR NOT Python_FOUND)
  message(STATUS "soadyn: Python bindings skipped (pybind11 or Python development files missing)")
  return()
endif()

pybind11_add_module(_soadyn MODULE NO_EXTRAS module.cpp py_arrays.cpp py_derivatives.cpp py_model.cpp
                    py_model_load.cpp py_model_properties.cpp py_rollout.cpp py_status.cpp py_step.cpp)
target_link_libraries(_soadyn PRIVATE soadyn::core soadyn::io soadyn::parallel soadyn_warnings)
set_target_properties(_soadyn PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/python/soadyn)
configure_file(soadyn/__init__.py ${CMAKE_BINARY_DIR}/python/soadyn/__init__.py COPYONLY)
# Installed as <prefix>/lib/python3.X/<site-packages or dist-packages, as the
# interpreter names it>/soadyn: on Debian, prefix /usr/local is on sys.path.
cmake_path(GET Python_SITEARCH FILENAME soadyn_site_dir)
set(SOADYN_INSTALL_PYTHONDIR lib/python${Python_VERSION_MAJOR}.${Python_VERSION_MINOR}/${soadyn_site_dir}
    CACHE STRING "Where `cmake --install` puts the soadyn Python package, relative to the prefix")
install(TARGETS _soadyn LIBRARY DESTINATION ${SOADYN_INSTALL_PYTHONDIR}/soadyn)
install(FILES soadyn/__init__.py DESTINATION ${SOADYN_INSTALL_PYTHONDIR}/soadyn)
set(SOADYN_PYTHON_DIR ${CMAKE_BINARY_DIR}/python PARENT_SCOPE)
set(SOADYN_PYTHON_EXECUTABLE ${Python_EXECUTABLE} PARENT_SCOPE)
