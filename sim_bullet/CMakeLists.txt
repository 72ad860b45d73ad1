# sim_bullet: Bullet worlds (kitchen replica, robot, six tasks, demonstrators) and the renderer
# they share. Depends on core only.
add_library(g2p_sim
  render/mesh.cc render/renderer.cc
  kitchen/hand_model.cc kitchen/objects.cc kitchen/layout.cc kitchen/world.cc kitchen/liquid.cc kitchen/recipes.cc kitchen/game.cc kitchen/player.cc kitchen/session.cc kitchen/replay.cc
)
find_package(PkgConfig REQUIRED)
pkg_check_modules(BULLET REQUIRED IMPORTED_TARGET bullet)
target_link_libraries(g2p_sim PUBLIC g2p_core Eigen3::Eigen PRIVATE PkgConfig::BULLET)
