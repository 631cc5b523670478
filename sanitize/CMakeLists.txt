# The simulation core (common, robot, terrain, env: everything below LibTorch) and its unit
# tests under ThreadSanitizer: `make test-tsan` from the top (the VecEnv's thread pool).
# ASan + UBSan runs of the whole suite come from the top build (`make test-asan`), and of
# the core in CI from fuzz/ (`make check-sanitized`): see docs/reliability.md.
cmake_minimum_required(VERSION 3.16)
project(ftquad_tsan CXX)
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
add_compile_options(-g -O1 -fno-omit-frame-pointer -fsanitize=thread)
add_link_options(-fsanitize=thread)

get_filename_component(ROOT "${CMAKE_CURRENT_SOURCE_DIR}/.." ABSOLUTE)  # tests compare paths
find_path(MUJOCO_INCLUDE_DIR mujoco/mujoco.h REQUIRED)
find_library(MUJOCO_LIBRARY mujoco REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(nlohmann_json REQUIRED)
find_package(Threads REQUIRED)
find_package(GTest REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(TINYXML2 REQUIRED IMPORTED_TARGET tinyxml2)

file(GLOB CORE_SOURCES ${ROOT}/src/ftquad/common/*.cpp ${ROOT}/src/ftquad/robot/*.cpp ${ROOT}/src/ftquad/terrain/*.cpp
     ${ROOT}/src/ftquad/env/*.cpp)
add_library(core STATIC ${CORE_SOURCES})
target_include_directories(core PUBLIC ${ROOT}/src ${MUJOCO_INCLUDE_DIR})
target_compile_definitions(core PRIVATE FTQUAD_CONFIG_DIR="${ROOT}/configs")
target_link_libraries(core PUBLIC ${MUJOCO_LIBRARY} yaml-cpp nlohmann_json::nlohmann_json Threads::Threads PkgConfig::TINYXML2)

include(${ROOT}/cmake/core_tests.cmake)
ftquad_add_core_tests(${ROOT} core)
