# game2policy: gameplay → affordance priors → few-shot robot policies.
cmake_minimum_required(VERSION 3.25)
project(game2policy VERSION 0.1.0 LANGUAGES C CXX)  # C: FindHDF5 probes with a C compile

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(G2P_SANITIZE "Build with AddressSanitizer + UndefinedBehaviorSanitizer" OFF)
option(G2P_NATIVE "Tune for this machine's CPU (-march=native): the kernels want AVX-512/AVX2 FMA" ON)
option(G2P_BUILD_TESTS "Build the GoogleTest suites" ON)
option(G2P_FUZZ "Build the readers' libFuzzer targets (tests/fuzz; clang; scripts/fuzz.sh)" OFF)

add_compile_options(-Wall -Wextra -Wpedantic -Wno-sign-compare)
# Nothing reads errno after a math call; with errno semantics GCC keeps sqrt (the optimisers',
# the norms') behind a scalar branch and cannot vectorise those loops. IEEE results are unchanged.
add_compile_options(-fno-math-errno)
# For the few files where GCC 12 warns of maybe-uninitialised values that are set (false
# positives); clang has no such option. Set on those files alone.
set(G2P_QUIET_UNINITIALIZED "$<$<CXX_COMPILER_ID:GNU>:-Wno-maybe-uninitialized>;-Wno-uninitialized")
set(G2P_EXPORTED_COMPILE_OPTIONS "")  # what a project built against this build must share (cmake/g2pConfig.cmake.in)
set(G2P_EXPORTED_LINK_OPTIONS "")
if(G2P_NATIVE)
  add_compile_options(-march=native)
  list(APPEND G2P_EXPORTED_COMPILE_OPTIONS -march=native)
endif()
if(CMAKE_BUILD_TYPE STREQUAL "Release")
  add_compile_options(-O3)
endif()
if(G2P_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
  list(APPEND G2P_EXPORTED_COMPILE_OPTIONS -fsanitize=address,undefined -fno-omit-frame-pointer)
  list(APPEND G2P_EXPORTED_LINK_OPTIONS -fsanitize=address,undefined)
endif()
if(G2P_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "G2P_FUZZ needs clang (libFuzzer): CC=clang CXX=clang++ cmake … -DG2P_FUZZ=ON")
  endif()
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-omit-frame-pointer
                      -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(TBB REQUIRED)
find_package(Boost 1.74 REQUIRED COMPONENTS program_options)
find_package(nlohmann_json 3 REQUIRED)

# Dependency direction (docs/design.md): core ← learners, sim_bullet ← experiments ← the g2p program.
add_subdirectory(core)
add_subdirectory(learners)
add_subdirectory(sim_bullet)
add_subdirectory(experiments)
if(G2P_FUZZ)  # the readers' fuzz targets: every library, instrumented; no suites, no notebooks
  add_subdirectory(tests/fuzz)
  return()
endif()
add_subdirectory(notebooks_cpp)

# A learner kept in a project of its own builds against this build folder:
# find_package(g2p CONFIG PATHS <build>) (docs/adding_a_learner.md).
export(TARGETS g2p_core g2p_data g2p_learners g2p_learners_whole g2p_sim g2p_experiments g2p_experiments_whole
       NAMESPACE g2p:: FILE ${PROJECT_BINARY_DIR}/g2pTargets.cmake)
configure_file(cmake/g2pConfig.cmake.in ${PROJECT_BINARY_DIR}/g2pConfig.cmake @ONLY)

if(G2P_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
