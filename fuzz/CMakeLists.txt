# libFuzzer targets, one per reader (docs/fuzzing.md). Configured only with -DRISKSPACE_FUZZ=ON and clang;
# scripts/fuzz configures the whole project that way in build-fuzz/ with
#   -fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=undefined
# in CMAKE_CXX_FLAGS (so the libraries are instrumented and sanitized) and builds the targets here, which
# link -fsanitize=fuzzer (libFuzzer's main).
#
# For each target NAME:
#   build-fuzz/bin/fuzz_NAME            the fuzzer
#   build-fuzz/fuzz/seeds/NAME/         its seed corpus: fuzz/seeds/NAME/ (small, hand-made) and files of
#                                       data/ and scenarios/ (the large recordings cut to their first lines)
#   build-fuzz/fuzz/corpus/NAME/        the corpus the runs grow (not committed)
#   build-fuzz/findings/NAME/           crash, timeout and out-of-memory inputs
#   tests/fuzz_regressions/NAME/        every finding, committed: replayed by the test fuzz_NAME_regressions
# ctest -L fuzz runs each fuzzer for RISKSPACE_FUZZ_SHORT_SECONDS (the test fuzz_NAME) and replays the
# regressions.
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "riskspace: RISKSPACE_FUZZ needs clang (libFuzzer): configure with -DCMAKE_CXX_COMPILER=clang++ "
                      "(scripts/fuzz does)")
endif()

set(RISKSPACE_FUZZ_SHORT_SECONDS 10 CACHE STRING "Seconds each fuzzer runs in the test fuzz_NAME (ctest -L fuzz)")
# Inputs up to 1 MB (the largest skeleton message a subscriber takes, larger than any seed), 10 s per input,
# 2 GB of memory (a reader that allocates more for a 1 MB input is a finding).
set(RISKSPACE_FUZZ_OPTIONS -max_len=1048576 -timeout=10 -rss_limit_mb=2048 -malloc_limit_mb=2048 -print_final_stats=1)
set(fuzz_findings ${PROJECT_BINARY_DIR}/findings)
set(fuzz_data ${PROJECT_SOURCE_DIR}/data)

# The first `lines` lines of `file` as seed `name` of `target`; BVH: the `Frames:` count made what is kept.
function(riskspace_fuzz_head target file name lines)
  file(STRINGS ${file} content LIMIT_COUNT ${lines})
  list(JOIN content "\n" text)
  if(name MATCHES "\\.bvh$")
    string(FIND "${text}" "Frame Time:" at)
    string(SUBSTRING "${text}" ${at} -1 motion)
    string(REGEX MATCHALL "\n" rows "${motion}")
    list(LENGTH rows frames)
    string(REGEX REPLACE "Frames: [0-9]+" "Frames: ${frames}" text "${text}")
  endif()
  file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/seeds/${target}/${name} "${text}\n")
endfunction()

# riskspace_fuzz(NAME SOURCE file DICT file [SEEDS files...] [DEFINITIONS defs...])
set(RISKSPACE_FUZZ_TARGETS "")
function(riskspace_fuzz name)
  cmake_parse_arguments(F "" "SOURCE;DICT" "SEEDS;DEFINITIONS" ${ARGN})
  set(exe fuzz_${name})
  add_executable(${exe} ${F_SOURCE})
  target_link_libraries(${exe} PRIVATE riskspace::riskspace)
  target_link_options(${exe} PRIVATE -fsanitize=fuzzer)
  target_compile_options(${exe} PRIVATE -Wall -Wextra)
  target_compile_definitions(${exe} PRIVATE RISKSPACE_FUZZ_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                                            RISKSPACE_FUZZ_DATA_DIR="${fuzz_data}" ${F_DEFINITIONS})
  # The seed corpus, made afresh at each configure.
  set(seeds ${CMAKE_CURRENT_BINARY_DIR}/seeds/${name})
  file(REMOVE_RECURSE ${seeds})
  file(MAKE_DIRECTORY ${seeds} ${CMAKE_CURRENT_BINARY_DIR}/corpus/${name} ${fuzz_findings}/${name})
  file(GLOB own CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/seeds/${name}/*)
  if(own OR F_SEEDS)
    file(COPY ${own} ${F_SEEDS} DESTINATION ${seeds})
  endif()
  set(dict ${CMAKE_CURRENT_SOURCE_DIR}/dict/${F_DICT})
  set_target_properties(${exe} PROPERTIES RISKSPACE_FUZZ_DICT ${dict})
  add_test(NAME ${exe}
    COMMAND ${exe} ${RISKSPACE_FUZZ_OPTIONS} -max_total_time=${RISKSPACE_FUZZ_SHORT_SECONDS} -dict=${dict}
            -artifact_prefix=${fuzz_findings}/${name}/ ${CMAKE_CURRENT_BINARY_DIR}/corpus/${name} ${seeds})
  set_tests_properties(${exe} PROPERTIES LABELS fuzz TIMEOUT 300)
  # Every finding, replayed (each file run once).
  file(GLOB regressions CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/tests/fuzz_regressions/${name}/*)
  if(regressions)
    add_test(NAME ${exe}_regressions COMMAND ${exe} ${RISKSPACE_FUZZ_OPTIONS} ${regressions})
    set_tests_properties(${exe}_regressions PROPERTIES LABELS fuzz TIMEOUT 300)
  endif()
  set(RISKSPACE_FUZZ_TARGETS ${RISKSPACE_FUZZ_TARGETS} ${exe} PARENT_SCOPE)
endfunction()

file(GLOB urdf_seeds ${fuzz_data}/robots/*.urdf)
riskspace_fuzz(urdf SOURCE fuzz_urdf.cpp DICT xml.dict SEEDS ${urdf_seeds})
file(GLOB sidecar_seeds ${fuzz_data}/robots/*.riskspace.yaml)
riskspace_fuzz(urdf_sidecar SOURCE fuzz_urdf_sidecar.cpp DICT yaml.dict SEEDS ${sidecar_seeds})
file(GLOB dh_seeds ${fuzz_data}/robots/*_dh.yaml)
riskspace_fuzz(dh SOURCE fuzz_dh.cpp DICT yaml.dict SEEDS ${dh_seeds})
file(GLOB_RECURSE scenario_seeds ${PROJECT_SOURCE_DIR}/scenarios/*.yaml)
riskspace_fuzz(scenario SOURCE fuzz_scenario.cpp DICT yaml.dict SEEDS ${scenario_seeds})

# One target per recording format (and `auto`, which detects it), with the source name its files have.
set(recording_formats
  "auto|Auto|fuzz_recording" "bvh|Bvh|fuzz.bvh" "kinect2_csv|Kinect2Csv|fuzz.csv" "openpose3d|OpenPose3d|fuzz.txt"
  "riskspace_csv|RiskspaceCsv|fuzz.csv" "azure_kinect_csv|AzureKinectCsv|fuzz.csv" "zed_csv|ZedCsv|fuzz.csv"
  "mediapipe_jsonl|MediaPipeJsonl|fuzz.jsonl" "openpose_json|OpenPoseJson|fuzz.json")
foreach(entry IN LISTS recording_formats)
  string(REPLACE "|" ";" entry "${entry}")
  list(GET entry 0 format)
  list(GET entry 1 enumerator)
  list(GET entry 2 source_name)
  set(dict csv.dict)
  if(format MATCHES "json")
    set(dict json.dict)
  endif()
  riskspace_fuzz(recording_${format} SOURCE fuzz_recording.cpp DICT ${dict}
                 DEFINITIONS RISKSPACE_FUZZ_FORMAT=${enumerator} RISKSPACE_FUZZ_SOURCE_NAME="${source_name}")
endforeach()
riskspace_fuzz_head(recording_bvh ${fuzz_data}/humans/cmu_02_01_walk.bvh cmu_02_01_walk.bvh 190)
riskspace_fuzz_head(recording_kinect2_csv ${fuzz_data}/humans/kinect2_reach_toward_sensor.csv kinect2_reach_toward_sensor.csv 5)
riskspace_fuzz_head(recording_openpose3d ${fuzz_data}/humans/openpose_table_assembly.txt openpose_table_assembly.txt 5)
# `auto` starts from every format's seeds.
file(GLOB_RECURSE auto_seeds ${CMAKE_CURRENT_BINARY_DIR}/seeds/recording_*/*)
file(COPY ${auto_seeds} DESTINATION ${CMAKE_CURRENT_BINARY_DIR}/seeds/recording_auto)

riskspace_fuzz(skeleton_frame SOURCE fuzz_skeleton_frame.cpp DICT json.dict)
riskspace_fuzz(ur_rtde SOURCE fuzz_ur_rtde.cpp DICT ur.dict)
riskspace_fuzz(ur_reverse SOURCE fuzz_ur_reverse.cpp DICT ur.dict SEEDS ${fuzz_data}/ur/external_control.urscript)

add_custom_target(riskspace_fuzzers DEPENDS ${RISKSPACE_FUZZ_TARGETS})
# The targets' names and dictionaries, for scripts/fuzz.
set(list_text "")
foreach(exe IN LISTS RISKSPACE_FUZZ_TARGETS)
  get_target_property(dict ${exe} RISKSPACE_FUZZ_DICT)
  string(REGEX REPLACE "^fuzz_" "" name ${exe})
  string(APPEND list_text "${name} ${dict}\n")
endforeach()
file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/targets.txt "${list_text}")

# Unit tests that also run here, under AddressSanitizer and UndefinedBehaviorSanitizer (label sanitized): the
# readers' and parsers' tests, fast enough for CI (scripts/sanitize runs the whole suite sanitized). Not the
# tests with the allocation counter (ALLOC, e.g. skeleton_stream_test): its operator new runs before clang's
# static ASan runtime is initialised ("CHECK failed: asan_posix.cpp ... tsd_key_inited").
set(RISKSPACE_SANITIZED_TESTS reliability_test urdf_test dh_test scenario_test human_recording_test tracker_formats_test
    ur_protocol_test)
if(RISKSPACE_BUILD_TESTS)
  foreach(t IN LISTS RISKSPACE_SANITIZED_TESTS)
    if(NOT TARGET ${t})
      message(FATAL_ERROR "riskspace: RISKSPACE_SANITIZED_TESTS names ${t}, which is no test")
    endif()
    add_test(NAME sanitized_${t} COMMAND ${t})
    set_tests_properties(sanitized_${t} PROPERTIES LABELS sanitized TIMEOUT 600
      ENVIRONMENT "ASAN_OPTIONS=detect_leaks=1;UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1")
  endforeach()
  add_custom_target(riskspace_sanitized_tests DEPENDS ${RISKSPACE_SANITIZED_TESTS})
endif()
