# sim_bullet: Bullet worlds (kitchen replica, robot, six tasks, renderer, demonstrators).
# No sources yet (issues 3 and 5); the target fixes the dependency direction: core only.
add_library(g2p_sim INTERFACE)
target_link_libraries(g2p_sim INTERFACE g2p_core)
