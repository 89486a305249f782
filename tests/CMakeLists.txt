find_package(GTest REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
add_subdirectory(${PROJECT_SOURCE_DIR}/reference ${PROJECT_BINARY_DIR}/reference)

add_library(riskspace_test_main STATIC support/test_main.cpp)
target_include_directories(riskspace_test_main PUBLIC support)
target_link_libraries(riskspace_test_main PUBLIC GTest::gtest riskspace::riskspace)

# The randomized suites (those reading --samples and --seed) run twice: at their fixed default seed, and as
# <name>_seed2 at a second seed that changes with every commit (the first 7 hex digits of the commit's hash,
# read at configure time; RISKSPACE_SECOND_SEED sets it by hand), so that a seed-dependent failure shows.
# Each run prints its seed ("[ options  ] ... seed=S"); `<test> --seed S` repeats it.
set(RISKSPACE_SECOND_SEED "" CACHE STRING "seed of the second run of the randomized tests (empty: from the commit hash)")
set(riskspace_second_seed "${RISKSPACE_SECOND_SEED}")
if(riskspace_second_seed STREQUAL "")
  execute_process(COMMAND git rev-parse --short=7 HEAD WORKING_DIRECTORY ${PROJECT_SOURCE_DIR}
                  OUTPUT_VARIABLE riskspace_commit OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET RESULT_VARIABLE git_rc)
  if(git_rc EQUAL 0 AND riskspace_commit MATCHES "^[0-9a-f]+$")
    math(EXPR riskspace_second_seed "0x${riskspace_commit}")
  else()
    string(TIMESTAMP riskspace_second_seed "%Y%m%d")  # no git: the date
  endif()
endif()
message(STATUS "riskspace: second seed of the randomized tests: ${riskspace_second_seed}")

# riskspace_test(NAME SOURCES ... LABELS ... [LIBS ...] [ALLOC] [SEEDED])
function(riskspace_test name)
  cmake_parse_arguments(T "ALLOC;SEEDED" "" "SOURCES;LABELS;LIBS" ${ARGN})
  set(sources ${T_SOURCES})
  if(T_ALLOC)
    list(APPEND sources support/alloc_counter.cpp)
  endif()
  add_executable(${name} ${sources})
  target_link_libraries(${name} PRIVATE riskspace_test_main ${T_LIBS})
  target_compile_definitions(${name} PRIVATE RISKSPACE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  target_compile_options(${name} PRIVATE -Wall -Wextra)
  add_test(NAME ${name} COMMAND ${name})
  set_tests_properties(${name} PROPERTIES LABELS "${T_LABELS}")
  if(T_SEEDED)
    add_test(NAME ${name}_seed2 COMMAND ${name} --seed ${riskspace_second_seed})
    set_tests_properties(${name}_seed2 PROPERTIES LABELS "${T_LABELS};seed2")
  endif()
endfunction()

riskspace_test(model_test SOURCES model_test.cpp LABELS unit)
riskspace_test(urdf_test SOURCES urdf_test.cpp LABELS unit)
riskspace_test(mesh_test SOURCES mesh_test.cpp LABELS mesh)
riskspace_test(reliability_test SOURCES reliability_test.cpp LABELS reliability)
riskspace_test(dh_test SOURCES dh_test.cpp LABELS unit SEEDED)
riskspace_test(kinematics_test SOURCES kinematics_test.cpp LABELS unit ALLOC SEEDED)
riskspace_test(kinematics_fd_test SOURCES kinematics_fd_test.cpp LABELS fd SEEDED)
riskspace_test(kinematics_kdl_test SOURCES kinematics_kdl_test.cpp LABELS kdl LIBS riskspace_reference SEEDED)
riskspace_test(readme_test SOURCES readme_test.cpp LABELS unit)
riskspace_test(live_test SOURCES live_test.cpp LABELS live ALLOC)
set_tests_properties(live_test PROPERTIES RUN_SERIAL TRUE TIMEOUT 300)
if(TARGET riskspace_cli)
  riskspace_test(cli_test SOURCES cli_test.cpp LABELS "unit;cli" LIBS nlohmann_json::nlohmann_json)
  target_compile_definitions(cli_test PRIVATE RISKSPACE_CLI="$<TARGET_FILE:riskspace_cli>")
  riskspace_test(cli_run_test SOURCES cli_run_test.cpp LABELS "cli;sim" LIBS nlohmann_json::nlohmann_json)
  target_compile_definitions(cli_run_test PRIVATE RISKSPACE_CLI="$<TARGET_FILE:riskspace_cli>")
  riskspace_test(cli_reliability_test SOURCES cli_reliability_test.cpp LABELS "cli;reliability" LIBS nlohmann_json::nlohmann_json)
  target_compile_definitions(cli_reliability_test PRIVATE RISKSPACE_CLI="$<TARGET_FILE:riskspace_cli>")
endif()

# The package as users get it (tests/consumer/run_consumer.cmake): from the build tree and from one install
# prefix, the umbrella target (examples/01_quickstart.cpp) and riskspace::core alone (its link line checked).
find_program(RISKSPACE_READELF readelf REQUIRED)
find_program(RISKSPACE_LDD ldd REQUIRED)
set(consumer_args -DSOURCE_DIR=${PROJECT_SOURCE_DIR} -DBUILD_DIR=${PROJECT_BINARY_DIR}
    -DPREFIX=${PROJECT_BINARY_DIR}/consumer/prefix -DCXX=${CMAKE_CXX_COMPILER}
    -DREADELF=${RISKSPACE_READELF} -DLDD=${RISKSPACE_LDD})
add_test(NAME consumer_install
  COMMAND ${CMAKE_COMMAND} ${consumer_args} -DSTEP=install -P ${CMAKE_CURRENT_SOURCE_DIR}/consumer/run_consumer.cmake)
set_tests_properties(consumer_install PROPERTIES LABELS consumer FIXTURES_SETUP riskspace_prefix)
foreach(package build-tree install)
  foreach(consumer umbrella core)
    set(name consumer_${package}_${consumer})
    string(REPLACE "-" "_" name ${name})
    add_test(NAME ${name}
      COMMAND ${CMAKE_COMMAND} ${consumer_args} -DSTEP=consumer -DPACKAGE=${package} -DCONSUMER=${consumer}
              -DWORK_DIR=${PROJECT_BINARY_DIR}/consumer/${package}_${consumer}
              -P ${CMAKE_CURRENT_SOURCE_DIR}/consumer/run_consumer.cmake)
    set_tests_properties(${name} PROPERTIES LABELS consumer)
    if(package STREQUAL "install")
      set_tests_properties(${name} PROPERTIES FIXTURES_REQUIRED riskspace_prefix)
    endif()
  endforeach()
endforeach()

find_package(fcl REQUIRED)
riskspace_test(geometry_fcl_test SOURCES geometry_fcl_test.cpp LABELS fcl LIBS fcl SEEDED)
riskspace_test(risk_fd_test SOURCES risk_fd_test.cpp LABELS fd SEEDED)
riskspace_test(risk_test SOURCES risk_test.cpp LABELS unit ALLOC SEEDED)
riskspace_test(geometry_test SOURCES geometry_test.cpp LABELS unit ALLOC SEEDED)
riskspace_test(controller_test SOURCES controller_test.cpp LABELS controller ALLOC SEEDED)
riskspace_test(nominal_test SOURCES nominal_test.cpp LABELS controller ALLOC SEEDED)
riskspace_test(trajectory_test SOURCES trajectory_test.cpp LABELS unit ALLOC)
riskspace_test(baselines_test SOURCES baselines_test.cpp LABELS controller SEEDED)
riskspace_test(avoidance_test SOURCES avoidance_test.cpp LABELS controller SEEDED)
riskspace_test(limits_test SOURCES limits_test.cpp LABELS "limits;controller" SEEDED)
riskspace_test(alloc_test SOURCES alloc_test.cpp LABELS "alloc;sim" ALLOC)
if(RISKSPACE_HAVE_MUJOCO)
  riskspace_test(mujoco_plant_test SOURCES mujoco_plant_test.cpp LABELS mujoco SEEDED)
endif()
riskspace_test(paper_test SOURCES paper_test.cpp LABELS paper)
riskspace_test(scenario_test SOURCES scenario_test.cpp LABELS unit)
riskspace_test(simulator_test SOURCES simulator_test.cpp LABELS "unit;sim" ALLOC)
riskspace_test(scenario_docs_test SOURCES scenario_docs_test.cpp LABELS unit)
riskspace_test(run_folder_test SOURCES run_folder_test.cpp LABELS "unit;sim" LIBS nlohmann_json::nlohmann_json)
riskspace_test(ssm_test SOURCES ssm_test.cpp LABELS "ssm;sim" LIBS nlohmann_json::nlohmann_json)
riskspace_test(human_recording_test SOURCES human_recording_test.cpp LABELS human)
riskspace_test(human_test SOURCES human_test.cpp LABELS "human;sim" ALLOC)
riskspace_test(tracker_formats_test SOURCES tracker_formats_test.cpp LABELS human)
riskspace_test(human_placement_test SOURCES human_placement_test.cpp LABELS human)
if(TARGET riskspace_cli)
  target_compile_definitions(human_placement_test PRIVATE RISKSPACE_CLI="$<TARGET_FILE:riskspace_cli>")
  add_dependencies(human_placement_test riskspace_cli)
endif()
if(TARGET riskspace_cli)
  riskspace_test(recording_cli_test SOURCES recording_cli_test.cpp LABELS "cli;human" LIBS nlohmann_json::nlohmann_json)
  target_compile_definitions(recording_cli_test PRIVATE RISKSPACE_CLI="$<TARGET_FILE:riskspace_cli>")
endif()
riskspace_test(skeleton_stream_test SOURCES skeleton_stream_test.cpp LABELS live LIBS nlohmann_json::nlohmann_json ALLOC SEEDED)
set_tests_properties(skeleton_stream_test skeleton_stream_test_seed2 PROPERTIES TIMEOUT 300)
if(TARGET riskspace_cli)
  riskspace_test(skeleton_stream_cli_test SOURCES skeleton_stream_cli_test.cpp LABELS "live;cli")
  target_compile_definitions(skeleton_stream_cli_test PRIVATE RISKSPACE_CLI="$<TARGET_FILE:riskspace_cli>")
  set_tests_properties(skeleton_stream_cli_test PROPERTIES TIMEOUT 300)
endif()
if(TARGET riskspace_cli AND RISKSPACE_HAVE_REPORT_VIEWER)
  riskspace_test(report_cli_test SOURCES report_cli_test.cpp LABELS "cli;report" LIBS nlohmann_json::nlohmann_json)
  target_compile_definitions(report_cli_test PRIVATE RISKSPACE_CLI="$<TARGET_FILE:riskspace_cli>")
  add_test(NAME report_browser
    COMMAND ${CMAKE_COMMAND} -DCLI=$<TARGET_FILE:riskspace_cli> -DNODE=${NODE_EXECUTABLE} -DSOURCE_DIR=${PROJECT_SOURCE_DIR}
            -DWORK_DIR=${PROJECT_BINARY_DIR}/report_browser -DSCREENSHOT=${PROJECT_BINARY_DIR}/report_screenshot.png
            -P ${CMAKE_CURRENT_SOURCE_DIR}/browser/run_report_test.cmake)
  set_tests_properties(report_browser PROPERTIES LABELS browser)
endif()
# MCAP export (docs/mcap.md): the writer byte by byte, the export against the run folder, and the file read
# back by an independent reader (@mcap/core from npm, in report/node_modules).
if(TARGET riskspace_cli)
  riskspace_test(mcap_test SOURCES mcap_test.cpp LABELS "mcap;cli" LIBS nlohmann_json::nlohmann_json)
  target_compile_definitions(mcap_test PRIVATE RISKSPACE_CLI="$<TARGET_FILE:riskspace_cli>")
  if(NODE_EXECUTABLE AND EXISTS ${PROJECT_SOURCE_DIR}/report/node_modules/@mcap/core)
    add_test(NAME mcap_reader
      COMMAND ${CMAKE_COMMAND} -DCLI=$<TARGET_FILE:riskspace_cli> -DNODE=${NODE_EXECUTABLE} -DSOURCE_DIR=${PROJECT_SOURCE_DIR}
              -DWORK_DIR=${PROJECT_BINARY_DIR}/mcap_reader -P ${CMAKE_CURRENT_SOURCE_DIR}/mcap/run_mcap_reader_test.cmake)
    set_tests_properties(mcap_reader PROPERTIES LABELS "mcap;node")
  elseif(RISKSPACE_REQUIRE_REPORT_VIEWER)
    message(FATAL_ERROR "riskspace: the MCAP reader test needs node and report/node_modules/@mcap/core; run scripts/install-deps")
  endif()
endif()

# The live runtime's Universal Robots interface (docs/ur.md): byte layouts, the port against the simulated
# controller on 127.0.0.1, the robot-sim command.
riskspace_test(ur_protocol_test SOURCES ur_protocol_test.cpp LABELS "live;unit" SEEDED)
riskspace_test(ur_loopback_test SOURCES ur_loopback_test.cpp LABELS live ALLOC)
if(TARGET riskspace_cli)
  riskspace_test(live_e2e_test SOURCES live_e2e_test.cpp LABELS "live;cli" LIBS nlohmann_json::nlohmann_json)
  target_compile_definitions(live_e2e_test PRIVATE RISKSPACE_CLI="$<TARGET_FILE:riskspace_cli>")
  set_tests_properties(live_e2e_test PROPERTIES RUN_SERIAL TRUE TIMEOUT 400)
  riskspace_test(ur_cli_test SOURCES ur_cli_test.cpp LABELS "live;cli" LIBS nlohmann_json::nlohmann_json)
  target_compile_definitions(ur_cli_test PRIVATE RISKSPACE_CLI="$<TARGET_FILE:riskspace_cli>")
endif()

# The Python module (docs/python.md): pytest on tests/python/ with the build's module, one ctest test per file;
# test_examples runs examples/python/.
if(RISKSPACE_HAVE_PYTHON)
  set(python_tests test_law.py test_fd.py test_scenario.py test_errors.py test_examples.py test_gil_and_export.py)
  set(python_env "PYTHONPATH=${RISKSPACE_PYTHON_MODULE_DIR}" "PYTHONDONTWRITEBYTECODE=1" "MPLBACKEND=Agg"
      "RISKSPACE_SOURCE_DIR=${PROJECT_SOURCE_DIR}")
  if(TARGET riskspace_cli)
    list(APPEND python_env "RISKSPACE_CLI=$<TARGET_FILE:riskspace_cli>")
  endif()
  file(MAKE_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}/pytest)
  foreach(file IN LISTS python_tests)
    string(REGEX REPLACE "\\.py$" "" name ${file})
    add_test(NAME python_${name}
      COMMAND ${Python_EXECUTABLE} -m pytest -q -p no:cacheprovider --basetemp=${CMAKE_CURRENT_BINARY_DIR}/pytest/${name}
              ${CMAKE_CURRENT_SOURCE_DIR}/python/${file}
      WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/python)
    set_tests_properties(python_${name} PROPERTIES LABELS python ENVIRONMENT "${python_env}")
  endforeach()
endif()
# The soak test's short version (docs/soak.md; scripts/soak runs the hour).
if(TARGET riskspace_soak)
  riskspace_test(soak_test SOURCES soak_test.cpp LABELS soak LIBS nlohmann_json::nlohmann_json)
  target_compile_definitions(soak_test PRIVATE RISKSPACE_SOAK="$<TARGET_FILE:riskspace_soak>")
  add_dependencies(soak_test riskspace_soak)
  set_tests_properties(soak_test PROPERTIES TIMEOUT 300)
endif()
