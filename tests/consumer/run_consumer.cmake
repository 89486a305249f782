# The consumer tests (ctest label consumer): build a small project against the riskspace package, from
# the build tree or from an install prefix, as a user's would, and run it.
#
#   -DSTEP=install    installs the build tree into PREFIX (once; the install tests share it)
#   -DSTEP=consumer   -DPACKAGE=build-tree|install -DCONSUMER=umbrella|core: configures and builds the
#                     consumer project in WORK_DIR against the package, checks that it got C++20 from the
#                     targets and found the package where it should, and runs it. For core alone it also
#                     checks what the executable links (its link line, NEEDED entries and ldd): none of
#                     yaml-cpp, urdfdom, assimp, qhull, MuJoCo, TinyXML, console_bridge, riskspace_sim, riskspace_io. The
#                     umbrella consumer runs the same check and must see yaml-cpp and urdfdom there, so the
#                     check is known to see them.
# Also: -DSOURCE_DIR=... -DBUILD_DIR=... -DPREFIX=... -DWORK_DIR=... -DCXX=<compiler> -DREADELF=... -DLDD=...
cmake_minimum_required(VERSION 3.25)

function(run)
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "failed (${rc}): ${ARGN}\n${out}\n${err}")
  endif()
  message("${out}")
endfunction()

if(STEP STREQUAL "install")
  file(REMOVE_RECURSE ${PREFIX})
  run(${CMAKE_COMMAND} --install ${BUILD_DIR} --prefix ${PREFIX})
  if(NOT EXISTS ${PREFIX}/share/riskspace/robots/ur5e.urdf)
    message(FATAL_ERROR "the robot data was not installed")
  endif()
  foreach(file IN ITEMS riskspaceConfig riskspaceConfigVersion riskspaceTargets riskspaceCoreTargets riskspaceSimTargets
                        riskspaceIoTargets)
    file(GLOB_RECURSE found ${PREFIX}/${file}.cmake)
    if(NOT found)
      message(FATAL_ERROR "no ${file}.cmake under ${PREFIX}")
    endif()
  endforeach()
  return()
endif()

if(NOT STEP STREQUAL "consumer")
  message(FATAL_ERROR "STEP must be install or consumer")
endif()
if(CONSUMER STREQUAL "umbrella")
  set(project_dir ${SOURCE_DIR}/tests/consumer)
  set(target consumer)
  set(extra -DRISKSPACE_EXAMPLE=${SOURCE_DIR}/examples/01_quickstart.cpp)
elseif(CONSUMER STREQUAL "core")
  set(project_dir ${SOURCE_DIR}/tests/consumer/core)
  set(target core_only)
  set(extra "")
else()
  message(FATAL_ERROR "CONSUMER must be umbrella or core")
endif()
if(PACKAGE STREQUAL "build-tree")
  set(where -Driskspace_DIR=${BUILD_DIR})
  set(expected_dir ${BUILD_DIR})
elseif(PACKAGE STREQUAL "install")
  set(where -DCMAKE_PREFIX_PATH=${PREFIX})
  set(expected_dir ${PREFIX})
else()
  message(FATAL_ERROR "PACKAGE must be build-tree or install")
endif()

# Makefiles, whatever the parent uses: the check below reads the link command from link.txt.
file(REMOVE_RECURSE ${WORK_DIR})
run(${CMAKE_COMMAND} -S ${project_dir} -B ${WORK_DIR} -G "Unix Makefiles" -DCMAKE_BUILD_TYPE=Release
    -DCMAKE_CXX_COMPILER=${CXX} ${where} ${extra})

# It found the package it was pointed at (not another copy).
file(STRINGS ${WORK_DIR}/CMakeCache.txt found_dir REGEX "^riskspace_DIR:")
string(REGEX REPLACE "^riskspace_DIR:[A-Z]+=" "" found_dir "${found_dir}")
file(REAL_PATH "${found_dir}" found_dir)
file(REAL_PATH "${expected_dir}" expected_dir)
string(FIND "${found_dir}/" "${expected_dir}/" at)
if(NOT at EQUAL 0)
  message(FATAL_ERROR "the consumer found riskspace in ${found_dir}, not under ${expected_dir}")
endif()

# C++20 comes from the targets (the consumer projects set no standard).
file(READ ${WORK_DIR}/CMakeFiles/${target}.dir/flags.make flags)
if(NOT flags MATCHES "-std=(c|gnu)\\+\\+(20|2a)")
  message(FATAL_ERROR "the consumer's compile flags ask for no C++20: riskspace's targets must carry cxx_std_20\n${flags}")
endif()
run(${CMAKE_COMMAND} --build ${WORK_DIR})
run(${WORK_DIR}/${target})

# What the executable links. `forbidden` are library names; each hit is reported with where it was seen.
set(forbidden yaml-cpp urdfdom assimp qhull mujoco tinyxml console_bridge riskspace_sim riskspace_io)
set(exe ${WORK_DIR}/${target})
set(hits "")
# 1. The link command CMake generated (the paths of this checkout and of the work folders removed first,
#    so that only library names can match).
file(READ ${WORK_DIR}/CMakeFiles/${target}.dir/link.txt link_line)
foreach(dir IN ITEMS WORK_DIR PREFIX BUILD_DIR SOURCE_DIR)  # inner folders first
  if(${dir})
    string(REPLACE "${${dir}}" "<${dir}>" link_line "${link_line}")
  endif()
endforeach()
string(TOLOWER "${link_line}" link_lower)
# 2. The executable's NEEDED entries.
execute_process(COMMAND ${READELF} -d ${exe} RESULT_VARIABLE rc OUTPUT_VARIABLE dynamic ERROR_VARIABLE err)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "${READELF} -d ${exe} failed: ${err}")
endif()
string(REGEX MATCHALL "\\(NEEDED\\)[^\n]*\\[[^]\n]+\\]" needed_lines "${dynamic}")
set(needed "")
foreach(line IN LISTS needed_lines)
  string(REGEX REPLACE ".*\\[([^]]+)\\].*" "\\1" lib "${line}")
  list(APPEND needed ${lib})
endforeach()
string(TOLOWER "${needed}" needed_lower)
# 3. Everything the loader brings in (ldd: NEEDED entries of the libraries too, so riskspace_core's own).
execute_process(COMMAND ${LDD} ${exe} RESULT_VARIABLE rc OUTPUT_VARIABLE loaded ERROR_VARIABLE err)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "${LDD} ${exe} failed: ${err}")
endif()
if(loaded MATCHES "not found")
  message(FATAL_ERROR "ldd ${exe}: a library is not found\n${loaded}")
endif()
set(loaded_names "")  # the first word of each line: a soname (not the path it resolved to) or the loader
string(REPLACE "\n" ";" loaded_lines "${loaded}")
foreach(line IN LISTS loaded_lines)
  string(STRIP "${line}" line)
  string(REGEX REPLACE "[ \t].*" "" name "${line}")
  get_filename_component(name "${name}" NAME)
  list(APPEND loaded_names ${name})
endforeach()
string(TOLOWER "${loaded_names}" loaded_lower)
foreach(lib IN LISTS forbidden)
  if(link_lower MATCHES "${lib}")
    list(APPEND hits "${lib} (link line)")
  endif()
  if(needed_lower MATCHES "lib${lib}")
    list(APPEND hits "${lib} (NEEDED)")
  endif()
  if(loaded_lower MATCHES "lib${lib}")
    list(APPEND hits "${lib} (ldd)")
  endif()
endforeach()
string(REPLACE ";" ", " hits_text "${hits}")
set(evidence "link line:\n${link_line}\nNEEDED: ${needed}\nldd:\n${loaded}")
# The check must be looking at the right thing: riskspace_core is on the line and in NEEDED.
if(NOT link_lower MATCHES "riskspace_core" OR NOT needed_lower MATCHES "libriskspace_core")
  message(FATAL_ERROR "riskspace_core is not on ${target}'s link line and in its NEEDED entries: the check reads "
                      "the wrong thing\n${evidence}")
endif()

if(CONSUMER STREQUAL "core")
  if(hits)
    message(FATAL_ERROR "the core-only consumer links what riskspace::core must not bring: ${hits_text}\n"
                        "riskspace::core is Eigen only (docs/architecture.md); a dependency of sim or io leaked into it.\n"
                        "${evidence}")
  endif()
  string(REPLACE ";" ", " forbidden_text "${forbidden}")
  message("core-only consumer: no ${forbidden_text} on its link line, in its NEEDED entries or in ldd")
else()
  # The umbrella brings io, and io's shared object needs yaml-cpp and urdfdom: the check must see them.
  if(NOT hits MATCHES "yaml-cpp \\(ldd\\)" OR NOT hits MATCHES "urdfdom \\(ldd\\)")
    message(FATAL_ERROR "the link check did not see yaml-cpp and urdfdom through the umbrella (saw: ${hits_text}); "
                        "it would not notice them in the core-only consumer either\n${evidence}")
  endif()
  message("umbrella consumer: the link check sees ${hits_text}")
endif()
