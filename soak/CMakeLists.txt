# riskspace_soak: the soak test (docs/soak.md; scripts/soak runs the hour, tests/soak_test.cpp a short one).
find_package(CLI11 REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
add_executable(riskspace_soak soak.cpp)
target_link_libraries(riskspace_soak PRIVATE riskspace::riskspace CLI11::CLI11 nlohmann_json::nlohmann_json)
target_compile_definitions(riskspace_soak PRIVATE RISKSPACE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_compile_options(riskspace_soak PRIVATE -Wall -Wextra)
