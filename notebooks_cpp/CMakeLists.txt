# notebooks_cpp: small programs that read what the pipeline wrote, one per picture or table.

# The first and last frames of every task replica (docs/media/task_gallery.png).
find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs)
add_executable(g2p_task_gallery task_gallery/task_gallery.cc)
target_include_directories(g2p_task_gallery PRIVATE ${OpenCV_INCLUDE_DIRS})
target_link_libraries(g2p_task_gallery PRIVATE g2p_sim ${OpenCV_LIBS})
set_target_properties(g2p_task_gallery PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
# GCC 12 reports a false -Wrestrict inside libstdc++ for inlined std::string concatenation.
target_compile_options(g2p_task_gallery PRIVATE -Wno-restrict)

# Readers of the results store (docs/formats.md) for users who plot their own way: every rollout
# of an experiment, and every cell's training curve, as tidy CSV.
foreach(notebook cells_csv learning_curves)
  add_executable(g2p_${notebook} ${notebook}/${notebook}.cc)
  target_link_libraries(g2p_${notebook} PRIVATE nlohmann_json::nlohmann_json)
  target_include_directories(g2p_${notebook} PRIVATE ${PROJECT_SOURCE_DIR})
  set_target_properties(g2p_${notebook} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
endforeach()
