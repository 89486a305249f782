set(RISKSPACE_EMBEDDED_FILES
  ${PROJECT_SOURCE_DIR}/data/robots/ur5e.urdf
  ${PROJECT_SOURCE_DIR}/data/robots/ur5e.riskspace.yaml
  ${PROJECT_SOURCE_DIR}/data/robots/panda.urdf
  ${PROJECT_SOURCE_DIR}/data/robots/panda.riskspace.yaml
  ${PROJECT_SOURCE_DIR}/data/robots/ur5e_dh.yaml
  ${PROJECT_SOURCE_DIR}/data/robots/panda_dh.yaml
  ${PROJECT_SOURCE_DIR}/data/ur/external_control.urscript)
set(embedded_cpp ${CMAKE_CURRENT_BINARY_DIR}/embedded_files.cpp)
string(REPLACE ";" "|" embedded_list "${RISKSPACE_EMBEDDED_FILES}")
add_custom_command(
  OUTPUT ${embedded_cpp}
  COMMAND ${CMAKE_COMMAND} -DOUTPUT=${embedded_cpp} "-DFILES=${embedded_list}"
          -P ${PROJECT_SOURCE_DIR}/cmake/embed_files.cmake
  DEPENDS ${RISKSPACE_EMBEDDED_FILES} ${PROJECT_SOURCE_DIR}/cmake/embed_files.cmake
  COMMENT "Embedding built-in robot files"
  VERBATIM)

# Three libraries that show the architecture and enforce it (docs/architecture.md):
#   riskspace::core  models, kinematics, geometry, scene, risk space, the avoidance laws and the cycle object,
#                    nominal controllers, trajectories, the human body and sensing models. Eigen only: a
#                    robot driver links this alone.
#   riskspace::sim   the simulator and the MuJoCo plant (MuJoCo private).
#   riskspace::io    files: URDF, DH, robot and scenario YAML, the built-in robots, human recording readers
#                    and writer, the run folder, collision meshes (urdfdom, yaml-cpp, nlohmann_json, assimp,
#                    qhull private). It links sim
#                    because a scenario file describes a simulation and a run folder records one.
#   riskspace::live  the live runtime (docs/live.md): skeleton frames over ZeroMQ, the robot port and its
#                    Universal Robots implementation (RTDE, reverse interface) and simulated stand-in, the
#                    real-time loop (libzmq private). Links core, sim and io.
# riskspace::riskspace is all four (existing users keep working).
set(riskspace_core_sources
  errors.cpp
  format.cpp
  shapes.cpp
  model.cpp
  kinematics.cpp
  geometry.cpp
  geometry_primitives.cpp
  geometry_box.cpp
  geometry_gjk.cpp
  scene.cpp
  risk.cpp
  linalg.cpp
  controller.cpp
  nominal.cpp
  trajectory.cpp
  baselines.cpp
  avoidance.cpp
  ssm.cpp
  timing.cpp
  human_skeleton.cpp
  human.cpp
  human_placement.cpp)
set(riskspace_sim_sources
  mujoco_plant.cpp
  simulator.cpp)
set(riskspace_io_sources
  yaml_util.cpp
  robot_yaml.cpp
  urdf.cpp
  mesh.cpp
  dh.cpp
  robots.cpp
  scenario.cpp
  run_folder.cpp
  mcap.cpp
  run_export.cpp
  human_recording.cpp
  human_recording_common.cpp
  human_recording_kinect.cpp
  human_recording_openpose.cpp
  human_recording_riskspace_csv.cpp
  human_recording_bvh.cpp
  human_recording_writer.cpp
  human_recording_vendor.cpp
  human_recording_json.cpp
  ${embedded_cpp})
set(riskspace_live_sources
  skeleton_frame.cpp
  skeleton_stream.cpp
  ur_protocol.cpp
  ur_socket.cpp
  ur_robot.cpp
  ur_sim.cpp
  live_loop.cpp)

function(riskspace_library name)
  add_library(riskspace_${name} SHARED ${ARGN})
  add_library(riskspace::${name} ALIAS riskspace_${name})
  target_include_directories(riskspace_${name}
    PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>
    PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_compile_features(riskspace_${name} PUBLIC cxx_std_20)
  target_compile_options(riskspace_${name} PRIVATE -Wall -Wextra -Wpedantic)
  set_target_properties(riskspace_${name} PROPERTIES
    VERSION ${PROJECT_VERSION} SOVERSION ${PROJECT_VERSION_MAJOR}.${PROJECT_VERSION_MINOR}
    EXPORT_NAME ${name} INSTALL_RPATH "$ORIGIN")  # the three find each other where they are installed
endfunction()

riskspace_library(core ${riskspace_core_sources})
target_link_libraries(riskspace_core PUBLIC Eigen3::Eigen)

riskspace_library(sim ${riskspace_sim_sources})
target_link_libraries(riskspace_sim PUBLIC riskspace_core)

find_package(nlohmann_json 3 REQUIRED)
# Collision meshes (STL, OBJ, COLLADA) are read by assimp and their convex hulls taken by qhull (reentrant).
find_package(assimp REQUIRED)
find_package(Qhull REQUIRED)
riskspace_library(io ${riskspace_io_sources})
target_link_libraries(riskspace_io PUBLIC riskspace_core riskspace_sim
                      PRIVATE urdfdom::urdfdom_model yaml-cpp nlohmann_json::nlohmann_json assimp::assimp Qhull::qhull_r)

find_package(cppzmq REQUIRED)
find_package(Threads REQUIRED)
riskspace_library(live ${riskspace_live_sources})
target_link_libraries(riskspace_live PUBLIC riskspace_core riskspace_sim riskspace_io
                      PRIVATE cppzmq nlohmann_json::nlohmann_json Threads::Threads)

add_library(riskspace INTERFACE)
add_library(riskspace::riskspace ALIAS riskspace)
target_link_libraries(riskspace INTERFACE riskspace_core riskspace_sim riskspace_io riskspace_live)
set_target_properties(riskspace PROPERTIES EXPORT_NAME riskspace)

# MuJoCo for the dynamic plant (optional: without it, MujocoPlant reports that it is unavailable).
option(RISKSPACE_REQUIRE_MUJOCO "Fail to configure without MuJoCo (scripts/test sets it)" OFF)
find_package(mujoco QUIET)
if(NOT mujoco_FOUND AND RISKSPACE_REQUIRE_MUJOCO)
  message(FATAL_ERROR "riskspace: MuJoCo not found (its CMake package needs libmujoco-dev, libqhull-dev and "
                      "libgl-dev); run scripts/install-deps")
endif()
if(mujoco_FOUND)
  # The plant edits the URDF with TinyXML before MuJoCo compiles it (urdfdom's dependency, so present).
  find_library(RISKSPACE_TINYXML_LIBRARY tinyxml REQUIRED)
  find_path(RISKSPACE_TINYXML_INCLUDE tinyxml.h REQUIRED)
  target_include_directories(riskspace_sim PRIVATE ${RISKSPACE_TINYXML_INCLUDE})
  target_link_libraries(riskspace_sim PRIVATE mujoco::mujoco ${RISKSPACE_TINYXML_LIBRARY})
  target_compile_definitions(riskspace_sim PRIVATE RISKSPACE_HAVE_MUJOCO=1)
  set(RISKSPACE_HAVE_MUJOCO ON PARENT_SCOPE)
  message(STATUS "riskspace: MuJoCo ${mujoco_VERSION} found, dynamic plant enabled")
else()
  message(STATUS "riskspace: MuJoCo not found, dynamic plant disabled")
endif()
# One export set per library, so that find_package(riskspace COMPONENTS core) imports core alone
# (cmake/riskspaceConfig.cmake.in); riskspaceTargets holds the umbrella. The top CMakeLists exports
# them for the build tree and installs them.
foreach(Name IN ITEMS Core Sim Io Live)
  string(TOLOWER ${Name} name)
  install(TARGETS riskspace_${name} EXPORT riskspace${Name}Targets
    LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
    ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
    RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR}
    INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
endforeach()
install(TARGETS riskspace EXPORT riskspaceTargets)
