# A robot driver's project: riskspace::core alone, found as a component (tests/consumer/core_only.cpp).
# It sets no C++ standard: riskspace::core brings C++20.
cmake_minimum_required(VERSION 3.25)
project(riskspace_core_consumer LANGUAGES CXX)

# An unknown component is not found.
find_package(riskspace 0.1 QUIET COMPONENTS no_such_component)
if(riskspace_FOUND)
  message(FATAL_ERROR "find_package(riskspace COMPONENTS no_such_component) reported the package found")
endif()

find_package(riskspace 0.1 REQUIRED COMPONENTS core)
if(NOT riskspace_core_FOUND OR NOT TARGET riskspace::core)
  message(FATAL_ERROR "COMPONENTS core did not import riskspace::core")
endif()
foreach(target sim io riskspace)  # the component brings core and nothing else
  if(TARGET riskspace::${target})
    message(FATAL_ERROR "COMPONENTS core also imported riskspace::${target}")
  endif()
endforeach()

add_executable(core_only ${CMAKE_CURRENT_SOURCE_DIR}/../core_only.cpp)
target_link_libraries(core_only PRIVATE riskspace::core)
