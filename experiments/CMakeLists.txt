# experiments: the registry, configs, sweeps, results, benchmarks and the g2p program.
add_custom_target(g2p_git_version
  COMMAND ${CMAKE_COMMAND} -DSRC=${PROJECT_SOURCE_DIR} -DOUT=${CMAKE_CURRENT_BINARY_DIR}/version.cc
          -DVERSION=${PROJECT_VERSION} -P ${PROJECT_SOURCE_DIR}/cmake/git_version.cmake
  BYPRODUCTS ${CMAKE_CURRENT_BINARY_DIR}/version.cc
  COMMENT "Recording the git hash")

# Every .cc of the experiment folders, but the program's main and the kernel benchmarks.
file(GLOB experiment_sources CONFIGURE_DEPENDS cli/*.cc pipeline/*.cc policy/*.cc video/*.cc affordance/*.cc
     bench/*.cc registry/*.cc report/*.cc)
list(REMOVE_ITEM experiment_sources ${CMAKE_CURRENT_SOURCE_DIR}/cli/main.cc ${CMAKE_CURRENT_SOURCE_DIR}/bench/kernels_bench.cc)
add_library(g2p_experiments ${experiment_sources} ${CMAKE_CURRENT_BINARY_DIR}/version.cc)
add_dependencies(g2p_experiments g2p_git_version)
find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs videoio dnn)
target_include_directories(g2p_experiments PRIVATE ${OpenCV_INCLUDE_DIRS})
target_link_libraries(g2p_experiments PRIVATE ${OpenCV_LIBS})
target_link_libraries(g2p_experiments PUBLIC g2p_learners_whole g2p_sim g2p_data Boost::program_options
                      PRIVATE nlohmann_json::nlohmann_json)
# Commands and the onnx backbone register themselves from objects nothing references: link whole.
add_library(g2p_experiments_whole INTERFACE)
target_link_libraries(g2p_experiments_whole INTERFACE "$<LINK_LIBRARY:WHOLE_ARCHIVE,g2p_experiments>")

add_executable(g2p cli/main.cc)
target_link_libraries(g2p PRIVATE g2p_experiments_whole)
# The program is build/g2p, not build/experiments/g2p.
set_target_properties(g2p PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})

# Google Benchmark micro-benchmarks of single kernels (not run by ctest: speed is not a test).
find_package(benchmark REQUIRED)
add_executable(g2p_kernels_bench bench/kernels_bench.cc)
target_link_libraries(g2p_kernels_bench PRIVATE g2p_core benchmark::benchmark)
set_target_properties(g2p_kernels_bench PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
