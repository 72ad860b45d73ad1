# sim_bullet: Bullet worlds (kitchen replica, robot, six tasks, demonstrators) and the renderer
# they share. Depends on core only.
add_library(g2p_sim
  render/mesh.cc render/renderer.cc
  kitchen/hand_model.cc kitchen/objects.cc kitchen/layout.cc kitchen/world.cc kitchen/liquid.cc kitchen/recipes.cc kitchen/game.cc kitchen/player.cc kitchen/session.cc kitchen/replay.cc
  robot/panda.cc robot/arm.cc
  scenes/random_scene.cc
  tasks/task_instance.cc tasks/predicates.cc tasks/operator.cc tasks/demonstrator.cc tasks/pick_place_plan.cc tasks/libero_goal.cc tasks/registry.cc tasks/rollout.cc tasks/primitives.cc
)
find_package(PkgConfig REQUIRED)
pkg_check_modules(BULLET REQUIRED IMPORTED_TARGET bullet)
target_link_libraries(g2p_sim PUBLIC g2p_data Eigen3::Eigen PRIVATE PkgConfig::BULLET)
# GCC 12's false "maybe-uninitialized" inside its AVX-512 intrinsics when inlining Eigen's
# fixed-size products (as core/tensor/gemm.cc; some only in RelWithDebInfo): silence just those files.
set_source_files_properties(robot/panda.cc robot/arm.cc tasks/demonstrator.cc tasks/task_instance.cc PROPERTIES COMPILE_OPTIONS "${G2P_QUIET_UNINITIALIZED}")
