# notebooks_cpp: one small program per paper table/figure, writing its report section.

# The first and last frames of every task replica (docs/media/task_gallery.png).
find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs)
add_executable(g2p_task_gallery task_gallery/task_gallery.cc)
target_include_directories(g2p_task_gallery PRIVATE ${OpenCV_INCLUDE_DIRS})
target_link_libraries(g2p_task_gallery PRIVATE g2p_sim ${OpenCV_LIBS})
set_target_properties(g2p_task_gallery PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
# GCC 12 reports a false -Wrestrict inside libstdc++ for inlined std::string concatenation.
target_compile_options(g2p_task_gallery PRIVATE -Wno-restrict)
