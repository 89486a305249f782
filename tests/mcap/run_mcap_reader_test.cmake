# `riskspace export` read back by @mcap/core: runs the demo (a UR5e and a person) and the paper's
# Experiment 1 (a sphere, no person), exports each as MCAP (the demo's scene at the default 50 Hz,
# Experiment 1's at every row), and has tests/mcap/mcap_reader_test.mjs check
# the file against the run folder. Usage:
#   cmake -DCLI=riskspace -DNODE=node -DSOURCE_DIR=... -DWORK_DIR=... -P run_mcap_reader_test.cmake
file(REMOVE_RECURSE ${WORK_DIR})
file(MAKE_DIRECTORY ${WORK_DIR})
foreach(run demo experiment1)
  if(run STREQUAL demo)
    set(args ${SOURCE_DIR}/scenarios/demo.yaml)
    set(scene_rate 50)  # the default
  else()
    set(args ${SOURCE_DIR}/scenarios/paper/experiment1.yaml --set duration=3)
    set(scene_rate 0)   # every row
  endif()
  execute_process(COMMAND ${CLI} run -q ${args} -o ${WORK_DIR}/${run} RESULT_VARIABLE rc)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "riskspace run failed for ${run} (${rc})")
  endif()
  execute_process(COMMAND ${CLI} export ${WORK_DIR}/${run} --mcap ${WORK_DIR}/${run}.mcap --scene-rate ${scene_rate} RESULT_VARIABLE rc)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "riskspace export failed for ${run} (${rc})")
  endif()
  execute_process(COMMAND ${NODE} ${SOURCE_DIR}/tests/mcap/mcap_reader_test.mjs ${WORK_DIR}/${run}.mcap ${WORK_DIR}/${run} ${scene_rate}
                  WORKING_DIRECTORY ${SOURCE_DIR}/report RESULT_VARIABLE rc)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "the MCAP reader test failed for ${run} (${rc})")
  endif()
endforeach()
