# The Python module `riskspace` (pybind11): docs/python.md. Built into build/python/ (import it with
# PYTHONPATH=build/python) and installed into the site-packages of the Python it was built for.
pybind11_add_module(riskspace_python
  src/module.cpp src/bind_model.cpp src/bind_geometry.cpp src/bind_risk.cpp src/bind_controller.cpp
  src/bind_human.cpp src/bind_simulator.cpp)
target_link_libraries(riskspace_python PRIVATE riskspace::riskspace)
target_compile_options(riskspace_python PRIVATE -Wall -Wextra)
set(RISKSPACE_PYTHON_MODULE_DIR ${PROJECT_BINARY_DIR}/python CACHE INTERNAL "")
set_target_properties(riskspace_python PROPERTIES
  OUTPUT_NAME riskspace
  LIBRARY_OUTPUT_DIRECTORY ${RISKSPACE_PYTHON_MODULE_DIR})

# Install where the interpreter finds its packages: its platlib (sysconfig) taken relative to the install
# prefix when it lies below it (the default prefix /usr/local and Debian's /usr/local/lib/python3.X/dist-packages),
# else lib/python3.X/site-packages below the prefix (then add that folder to PYTHONPATH).
execute_process(COMMAND ${Python_EXECUTABLE} -c "import sysconfig; print(sysconfig.get_path('platlib'))"
                OUTPUT_VARIABLE python_platlib OUTPUT_STRIP_TRAILING_WHITESPACE RESULT_VARIABLE platlib_failed)
set(site_default "${CMAKE_INSTALL_LIBDIR}/python${Python_VERSION_MAJOR}.${Python_VERSION_MINOR}/site-packages")
if(NOT platlib_failed AND python_platlib)
  cmake_path(IS_PREFIX CMAKE_INSTALL_PREFIX "${python_platlib}" NORMALIZE site_below_prefix)
  if(site_below_prefix)
    file(RELATIVE_PATH site_default "${CMAKE_INSTALL_PREFIX}" "${python_platlib}")
  endif()
endif()
set(RISKSPACE_PYTHON_INSTALL_DIR "${site_default}" CACHE STRING
    "Where cmake --install puts the Python module (relative: below the install prefix)")
file(RELATIVE_PATH python_to_lib "/prefix/${RISKSPACE_PYTHON_INSTALL_DIR}" "/prefix/${CMAKE_INSTALL_LIBDIR}")
set_target_properties(riskspace_python PROPERTIES INSTALL_RPATH "$ORIGIN/${python_to_lib}")
install(TARGETS riskspace_python LIBRARY DESTINATION ${RISKSPACE_PYTHON_INSTALL_DIR})
message(STATUS "riskspace: Python module for ${Python_EXECUTABLE} (${Python_VERSION}), installed to ${RISKSPACE_PYTHON_INSTALL_DIR}")
