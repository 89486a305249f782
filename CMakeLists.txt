cmake_minimum_required(VERSION 3.25)
project(riskspace VERSION 0.1.0 LANGUAGES CXX
        DESCRIPTION "Reactive collision avoidance for manipulators by virtual impedance in the risk space")

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(RISKSPACE_BUILD_TESTS "Build the tests" ON)
option(RISKSPACE_BUILD_BENCH "Build the benchmarks" ON)
option(RISKSPACE_BUILD_APPS "Build the riskspace command line program" ON)
option(RISKSPACE_BUILD_PYTHON "Build the Python module (when pybind11 and Python 3 with its headers are found)" ON)
option(RISKSPACE_REQUIRE_PYTHON "Fail when the Python module cannot be built" OFF)
option(RISKSPACE_FUZZ "Build the libFuzzer targets (fuzz/, docs/fuzzing.md; needs clang, scripts/fuzz sets it)" OFF)

# Executables go to build/bin so the README and scripts can name them.
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
set(CMAKE_LIBRARY_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/lib)
set(CMAKE_ARCHIVE_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/lib)

include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(urdfdom REQUIRED)
find_package(yaml-cpp REQUIRED)

add_subdirectory(src)
# The Python module (python/, docs/python.md): configure with -DPython_EXECUTABLE=... to pick the interpreter.
set(RISKSPACE_HAVE_PYTHON OFF)
if(RISKSPACE_BUILD_PYTHON)
  find_package(Python 3.8 COMPONENTS Interpreter Development.Module)
  if(Python_FOUND)
    set(PYBIND11_FINDPYTHON ON)
    find_package(pybind11 2.6 CONFIG QUIET)
  endif()
  if(Python_FOUND AND pybind11_FOUND)
    set(RISKSPACE_HAVE_PYTHON ON)
    add_subdirectory(python)
  elseif(RISKSPACE_REQUIRE_PYTHON)
    message(FATAL_ERROR "riskspace: the Python module needs Python 3 with its headers (python3-dev) and pybind11 (pybind11-dev)")
  else()
    message(STATUS "riskspace: no Python module (needs Python 3 with its headers and pybind11)")
  endif()
endif()
if(RISKSPACE_BUILD_APPS)
  add_subdirectory(apps)
  add_subdirectory(soak)
endif()
if(RISKSPACE_BUILD_TESTS)
  enable_testing()
  add_subdirectory(examples)
  add_subdirectory(tests)
endif()
if(RISKSPACE_BUILD_BENCH)
  add_subdirectory(bench)
endif()
if(RISKSPACE_FUZZ)
  enable_testing()
  add_subdirectory(fuzz)
endif()

# ---- install and export -------------------------------------------------------------------
# The package works from the build tree (-Driskspace_DIR=build) and from an install prefix: the same
# config and version files sit next to the targets files in both places. Each library has its own
# targets file (riskspaceCoreTargets.cmake, ...Sim..., ...Io...), riskspaceTargets.cmake has the
# umbrella riskspace::riskspace; the config loads the ones the asked-for components need.
install(DIRECTORY include/riskspace DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(DIRECTORY data/robots DESTINATION ${CMAKE_INSTALL_DATADIR}/riskspace)
install(FILES data/SOURCES.md DESTINATION ${CMAKE_INSTALL_DATADIR}/riskspace)
set(RISKSPACE_CMAKE_INSTALL_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/riskspace)
foreach(export_set IN ITEMS riskspaceCoreTargets riskspaceSimTargets riskspaceIoTargets riskspaceLiveTargets riskspaceTargets)
  export(EXPORT ${export_set} NAMESPACE riskspace:: FILE ${PROJECT_BINARY_DIR}/${export_set}.cmake)
  install(EXPORT ${export_set} NAMESPACE riskspace:: DESTINATION ${RISKSPACE_CMAKE_INSTALL_DIR})
endforeach()
configure_package_config_file(cmake/riskspaceConfig.cmake.in
  ${PROJECT_BINARY_DIR}/riskspaceConfig.cmake
  INSTALL_DESTINATION ${RISKSPACE_CMAKE_INSTALL_DIR})
write_basic_package_version_file(${PROJECT_BINARY_DIR}/riskspaceConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/riskspaceConfig.cmake ${PROJECT_BINARY_DIR}/riskspaceConfigVersion.cmake
        DESTINATION ${RISKSPACE_CMAKE_INSTALL_DIR})
