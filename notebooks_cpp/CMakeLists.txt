# notebooks_cpp: one small program per paper table/figure, writing its report section.
# No programs yet; they will depend on experiments (the top of the dependency order).
add_library(g2p_notebooks INTERFACE)
target_link_libraries(g2p_notebooks INTERFACE g2p_experiments)
