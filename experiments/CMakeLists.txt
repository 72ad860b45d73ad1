# experiments: the registry, configs, sweeps, results, benchmarks and the g2p program.
add_custom_target(g2p_git_version
  COMMAND ${CMAKE_COMMAND} -DSRC=${PROJECT_SOURCE_DIR} -DOUT=${CMAKE_CURRENT_BINARY_DIR}/version.cc
          -DVERSION=${PROJECT_VERSION} -P ${PROJECT_SOURCE_DIR}/cmake/git_version.cmake
  BYPRODUCTS ${CMAKE_CURRENT_BINARY_DIR}/version.cc
  COMMENT "Recording the git hash")

# Every .cc of the experiment folders, but the program's main and the kernel benchmarks.
file(GLOB experiment_sources CONFIGURE_DEPENDS cli/*.cc pipeline/*.cc policy/*.cc video/*.cc affordance/*.cc backbone/*.cc
     bench/*.cc registry/*.cc report/*.cc media/*.cc tune/*.cc)
list(REMOVE_ITEM experiment_sources ${CMAKE_CURRENT_SOURCE_DIR}/cli/main.cc ${CMAKE_CURRENT_SOURCE_DIR}/bench/kernels_bench.cc
     ${CMAKE_CURRENT_SOURCE_DIR}/media/opencv_module.cc)
add_library(g2p_experiments ${experiment_sources} ${CMAKE_CURRENT_BINARY_DIR}/version.cc)
add_dependencies(g2p_experiments g2p_git_version)
# imgcodecs and videoio (and their ~190 shared libraries) only in the media module, loaded on first
# use (media/files.h): linked into g2p they cost every command 0.35 s of dynamic loading.
find_package(OpenCV REQUIRED COMPONENTS core imgproc dnn)
target_include_directories(g2p_experiments PRIVATE ${OpenCV_INCLUDE_DIRS})
target_link_libraries(g2p_experiments PRIVATE opencv_core opencv_imgproc opencv_dnn ${CMAKE_DL_LIBS})
find_package(OpenCV REQUIRED COMPONENTS core imgcodecs videoio)
add_library(g2p_media MODULE media/opencv_module.cc)
target_include_directories(g2p_media PRIVATE ${PROJECT_SOURCE_DIR} ${OpenCV_INCLUDE_DIRS})
target_link_libraries(g2p_media PRIVATE opencv_core opencv_imgcodecs opencv_videoio)
set_target_properties(g2p_media PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}
                      CXX_VISIBILITY_PRESET hidden)
target_compile_definitions(g2p_experiments PRIVATE G2P_MEDIA_MODULE_BUILD_PATH="$<TARGET_FILE:g2p_media>"
                           G2P_SOURCE_DIR="${PROJECT_SOURCE_DIR}")  # ablations/ for an experiment kept elsewhere
add_dependencies(g2p_experiments g2p_media)
find_package(NLopt REQUIRED CONFIG)  # the tuner's optimisers (libnlopt-cxx-dev or libnlopt-dev: either target)
target_link_libraries(g2p_experiments PUBLIC g2p_learners_whole g2p_sim g2p_data Boost::program_options
                      PRIVATE nlohmann_json::nlohmann_json ${NLOPT_LIBRARIES})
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
