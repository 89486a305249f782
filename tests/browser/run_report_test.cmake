# The report in a real browser: runs the demo (a UR5e and a person), 4 s of the paper's Experiment 1 (a
# sphere, σ_min down to 1e-26) and 3 s of the Panda next to an OpenPose person (‖r₊‖ below 1e-3), writes
# their reports, and has headless Chromium check each
# (tests/browser/report_test.mjs). The demo's screenshot goes to SCREENSHOT. Usage:
#   cmake -DCLI=riskspace -DNODE=node -DSOURCE_DIR=... -DWORK_DIR=... -DSCREENSHOT=... -P run_report_test.cmake
file(REMOVE_RECURSE ${WORK_DIR})
file(MAKE_DIRECTORY ${WORK_DIR})
foreach(run demo experiment1 openpose_table_panda)
  if(run STREQUAL demo)
    set(args ${SOURCE_DIR}/scenarios/demo.yaml)
    set(shot ${SCREENSHOT})
  elseif(run STREQUAL experiment1)
    set(args ${SOURCE_DIR}/scenarios/paper/experiment1.yaml --set duration=4)
    set(shot ${WORK_DIR}/${run}.png)
  else()
    set(args ${SOURCE_DIR}/scenarios/${run}.yaml --set duration=3)
    set(shot ${WORK_DIR}/${run}.png)
  endif()
  execute_process(COMMAND ${CLI} run -q ${args} -o ${WORK_DIR}/${run} RESULT_VARIABLE rc)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "riskspace run failed for ${run} (${rc})")
  endif()
  execute_process(COMMAND ${CLI} report ${WORK_DIR}/${run} RESULT_VARIABLE rc)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "riskspace report failed for ${run} (${rc})")
  endif()
  message(STATUS "--- ${run}")
  execute_process(COMMAND ${NODE} ${SOURCE_DIR}/tests/browser/report_test.mjs ${WORK_DIR}/${run}/report.html
                          ${WORK_DIR}/${run}/summary.json ${shot}
                  WORKING_DIRECTORY ${SOURCE_DIR}/report RESULT_VARIABLE rc)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "the browser test failed for ${run} (${rc})")
  endif()
endforeach()
