set(RISKSPACE_EMBEDDED_FILES
  ${PROJECT_SOURCE_DIR}/data/robots/ur5e.urdf
  ${PROJECT_SOURCE_DIR}/data/robots/ur5e.riskspace.yaml
  ${PROJECT_SOURCE_DIR}/data/robots/panda.urdf
  ${PROJECT_SOURCE_DIR}/data/robots/panda.riskspace.yaml
  ${PROJECT_SOURCE_DIR}/data/robots/ur5e_dh.yaml
  ${PROJECT_SOURCE_DIR}/data/robots/panda_dh.yaml)
set(embedded_cpp ${CMAKE_CURRENT_BINARY_DIR}/embedded_files.cpp)
string(REPLACE ";" "|" embedded_list "${RISKSPACE_EMBEDDED_FILES}")
add_custom_command(
  OUTPUT ${embedded_cpp}
  COMMAND ${CMAKE_COMMAND} -DOUTPUT=${embedded_cpp} "-DFILES=${embedded_list}"
          -P ${PROJECT_SOURCE_DIR}/cmake/embed_files.cmake
  DEPENDS ${RISKSPACE_EMBEDDED_FILES} ${PROJECT_SOURCE_DIR}/cmake/embed_files.cmake
  COMMENT "Embedding built-in robot files"
  VERBATIM)

add_library(riskspace SHARED
  errors.cpp
  shapes.cpp
  model.cpp
  kinematics.cpp
  geometry.cpp
  scene.cpp
  risk.cpp
  linalg.cpp
  controller.cpp
  nominal.cpp
  trajectory.cpp
  baselines.cpp
  mujoco_plant.cpp
  simulator.cpp
  scenario.cpp
  recording.cpp
  human_recording.cpp
  human.cpp
  yaml_util.cpp
  robot_yaml.cpp
  urdf.cpp
  dh.cpp
  robots.cpp
  ${embedded_cpp})
add_library(riskspace::riskspace ALIAS riskspace)
target_include_directories(riskspace
  PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>
  PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_features(riskspace PUBLIC cxx_std_20)
find_package(nlohmann_json 3 REQUIRED)
target_link_libraries(riskspace PUBLIC Eigen3::Eigen PRIVATE urdfdom::urdfdom_model yaml-cpp nlohmann_json::nlohmann_json)
target_compile_options(riskspace PRIVATE -Wall -Wextra -Wpedantic)
# MuJoCo for the dynamic plant (optional: without it, MujocoPlant reports that it is unavailable).
option(RISKSPACE_REQUIRE_MUJOCO "Fail to configure without MuJoCo (scripts/test sets it)" OFF)
find_package(mujoco QUIET)
if(NOT mujoco_FOUND AND RISKSPACE_REQUIRE_MUJOCO)
  message(FATAL_ERROR "riskspace: MuJoCo not found (its CMake package needs libmujoco-dev, libqhull-dev and "
                      "libgl-dev); run scripts/install-deps")
endif()
if(mujoco_FOUND)
  target_link_libraries(riskspace PRIVATE mujoco::mujoco)
  target_compile_definitions(riskspace PRIVATE RISKSPACE_HAVE_MUJOCO=1)
  set(RISKSPACE_HAVE_MUJOCO ON PARENT_SCOPE)
  message(STATUS "riskspace: MuJoCo ${mujoco_VERSION} found, dynamic plant enabled")
else()
  message(STATUS "riskspace: MuJoCo not found, dynamic plant disabled")
endif()
set_target_properties(riskspace PROPERTIES
  VERSION ${PROJECT_VERSION} SOVERSION ${PROJECT_VERSION_MAJOR}.${PROJECT_VERSION_MINOR}
  EXPORT_NAME riskspace)
install(TARGETS riskspace EXPORT riskspaceTargets
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
  RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR}
  INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
