find_package(CLI11 REQUIRED)
find_package(nlohmann_json 3 REQUIRED)

# The report viewer (report/: three.js and uPlot, bundled by esbuild) is embedded when its npm packages are
# installed (scripts/install-deps does it); without them `riskspace report` says how to get it.
option(RISKSPACE_REPORT_VIEWER "Bundle the report viewer (needs report/node_modules)" ON)
option(RISKSPACE_REQUIRE_REPORT_VIEWER "Fail to configure without the report viewer (scripts/test sets it)" OFF)
find_program(NODE_EXECUTABLE node)
set(embed_files ${CMAKE_CURRENT_SOURCE_DIR}/riskspace/plot.py)
set(embed_depends ${CMAKE_CURRENT_SOURCE_DIR}/riskspace/plot.py)
set(report_dir ${PROJECT_SOURCE_DIR}/report)
if(RISKSPACE_REPORT_VIEWER AND NODE_EXECUTABLE AND EXISTS ${report_dir}/node_modules/esbuild AND EXISTS ${report_dir}/node_modules/three)
  file(GLOB report_sources CONFIGURE_DEPENDS ${report_dir}/src/*.js ${report_dir}/src/*.css)
  set(viewer_dir ${CMAKE_CURRENT_BINARY_DIR}/report_viewer)
  add_custom_command(
    OUTPUT ${viewer_dir}/report_viewer.js ${viewer_dir}/report_viewer.css
    COMMAND ${NODE_EXECUTABLE} ${report_dir}/build.mjs ${viewer_dir}
    DEPENDS ${report_sources} ${report_dir}/build.mjs ${report_dir}/package-lock.json
    WORKING_DIRECTORY ${report_dir}
    COMMENT "Bundling the report viewer"
    VERBATIM)
  list(APPEND embed_files ${viewer_dir}/report_viewer.js ${viewer_dir}/report_viewer.css)
  list(APPEND embed_depends ${viewer_dir}/report_viewer.js ${viewer_dir}/report_viewer.css)
  set(RISKSPACE_HAVE_REPORT_VIEWER ON PARENT_SCOPE)
  set(RISKSPACE_HAVE_REPORT_VIEWER ON)
  message(STATUS "riskspace: report viewer bundled from report/")
elseif(RISKSPACE_REQUIRE_REPORT_VIEWER)
  message(FATAL_ERROR "riskspace: the report viewer cannot be bundled: it needs node and report/node_modules "
                      "(esbuild, three); run scripts/install-deps")
else()
  message(STATUS "riskspace: no report viewer (report/node_modules missing; run scripts/install-deps)")
endif()
string(REPLACE ";" "|" embed_list "${embed_files}")
set(cli_embedded ${CMAKE_CURRENT_BINARY_DIR}/cli_embedded_files.cpp)
add_custom_command(
  OUTPUT ${cli_embedded}
  COMMAND ${CMAKE_COMMAND} -DOUTPUT=${cli_embedded} "-DFILES=${embed_list}"
          -DNAMESPACE=riskspace::cli -P ${PROJECT_SOURCE_DIR}/cmake/embed_files.cmake
  DEPENDS ${embed_depends} ${PROJECT_SOURCE_DIR}/cmake/embed_files.cmake
  COMMENT "Embedding the plot script and the report viewer"
  VERBATIM)
add_executable(riskspace_cli
  riskspace/main.cpp
  riskspace/info.cpp
  riskspace/run.cpp
  riskspace/plot.cpp
  riskspace/recording.cpp
  riskspace/report.cpp
  riskspace/export.cpp
  riskspace/live.cpp
  riskspace/stream.cpp
  riskspace/robot_sim.cpp
  ${cli_embedded})
target_include_directories(riskspace_cli PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/riskspace)
find_package(Threads REQUIRED)
set_target_properties(riskspace_cli PROPERTIES OUTPUT_NAME riskspace)
target_link_libraries(riskspace_cli PRIVATE riskspace::riskspace CLI11::CLI11 nlohmann_json::nlohmann_json Threads::Threads)
target_compile_options(riskspace_cli PRIVATE -Wall -Wextra -Wpedantic)
set_target_properties(riskspace_cli PROPERTIES INSTALL_RPATH "$ORIGIN/../${CMAKE_INSTALL_LIBDIR}")
install(TARGETS riskspace_cli RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
