# GoogleTest suites, one executable per source folder; tests/ mirrors the tree.
find_package(GTest REQUIRED)
include(GoogleTest)

function(g2p_test name)
  cmake_parse_arguments(T "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${T_SOURCES})
  target_link_libraries(${name} PRIVATE ${T_LIBS} Eigen3::Eigen GTest::gtest_main)
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR})
  target_compile_definitions(${name} PRIVATE G2P_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60)
endfunction()

# The tensor core alone (links no HDF5, Ceres, OpenCV or Bullet), then the data library.
g2p_test(core_tests LIBS g2p_core SOURCES
  core/gradcheck_ops_test.cc core/tensor_test.cc core/ops_values_test.cc core/nn_test.cc core/optim_test.cc
  core/safetensors_test.cc core/rng_test.cc core/geometry_test.cc core/training_test.cc core/gemm_test.cc
  core/npy_test.cc core/registry_config_test.cc core/checkpoint_test.cc core/output_lock_test.cc
  core/allocator_test.cc core/im2col_test.cc core/bootstrap_test.cc
)
g2p_test(data_tests LIBS g2p_data SOURCES
  core/data/recording_test.cc core/data/segment_test.cc core/data/grasp_intervals_test.cc
  core/data/palm_refinement_test.cc core/data/demos_io_test.cc core/data/analysis_test.cc core/data/labels_io_test.cc
  core/data/backbone_input_test.cc core/data/first_close_test.cc
)
g2p_test(learners_tests LIBS g2p_learners_whole SOURCES
  learners/affordance_heads_test.cc learners/affordance_eval_test.cc learners/pretrain_test.cc learners/frame_test.cc learners/conformance_test.cc
  learners/act_test.cc learners/pose_targets_test.cc learners/diffusion_test.cc learners/smolvla_test.cc learners/backbone_training_test.cc learners/feature_shift_test.cc
  learners/training_streams_test.cc
)
# A learner registered by macro from a static library of its own (as a user's learner would be),
# seen by the registry and by `g2p learners`.
add_library(g2p_test_learner STATIC testing/test_learner.cc)
target_link_libraries(g2p_test_learner PRIVATE g2p_learners_whole)
target_include_directories(g2p_test_learner PRIVATE ${PROJECT_SOURCE_DIR})
g2p_test(experiments_tests LIBS g2p_experiments_whole "$<LINK_LIBRARY:WHOLE_ARCHIVE,g2p_test_learner>" SOURCES
  experiments/frame_adapter_test.cc experiments/learner_registry_test.cc experiments/bench_data_test.cc experiments/features_storage_test.cc
  experiments/plan_merge_test.cc experiments/prior_plan_test.cc experiments/rollout_recorder_test.cc experiments/timings_test.cc
  experiments/feature_probe_test.cc
)

# The g2p program as a user runs it: exit codes and messages.
add_test(NAME cli.exit_codes_and_messages
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/experiments/cli_test.sh $<TARGET_FILE:g2p>)
g2p_test(sim_tests LIBS g2p_sim SOURCES
  sim_bullet/render_test.cc sim_bullet/hand_model_test.cc sim_bullet/kitchen_world_test.cc sim_bullet/liquid_test.cc sim_bullet/recipes_game_test.cc sim_bullet/player_test.cc sim_bullet/robot_test.cc sim_bullet/tasks_test.cc sim_bullet/task_profiles_test.cc sim_bullet/extraction_on_play_test.cc sim_bullet/random_scene_test.cc
)
add_test(NAME kitchen.play_recordings
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/experiments/play_test.sh $<TARGET_FILE:g2p> ${PROJECT_SOURCE_DIR})
add_test(NAME gameplay.extract_labels
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/experiments/extract_test.sh $<TARGET_FILE:g2p> ${PROJECT_SOURCE_DIR})
add_test(NAME tasks.demos_and_eval
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/experiments/robot_test.sh $<TARGET_FILE:g2p> ${PROJECT_SOURCE_DIR})
add_test(NAME affordance.features_pretrain_eval
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/experiments/affordance_test.sh $<TARGET_FILE:g2p> ${PROJECT_SOURCE_DIR})
foreach(campaign hostile_inputs kill_campaign)
  add_test(NAME io.${campaign}
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/experiments/campaign_test.sh ${campaign} $<TARGET_FILE:g2p> ${PROJECT_SOURCE_DIR})
endforeach()
add_test(NAME registry.run_resume_fail_report
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/experiments/registry_test.sh $<TARGET_FILE:g2p>)
add_test(NAME tune.probe_local_global_resume
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/experiments/tune_test.sh $<TARGET_FILE:g2p>)
# The sub-goal oracle's instrument: it finds a displacement the frame decides, and none in noise.
add_test(NAME scripts.subgoal_oracle
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/experiments/subgoal_oracle_test.py)
# Starts its own single-node Slurm (scripts/setup.sh --cluster installs it); skipped without it.
add_test(NAME registry.slurm_backend
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/experiments/slurm_test.sh $<TARGET_FILE:g2p>)
# GCC 12's AVX-512 false positive inside Eigen's fixed-size products (see core/CMakeLists.txt).
set_source_files_properties(sim_bullet/robot_test.cc PROPERTIES COMPILE_OPTIONS "${G2P_QUIET_UNINITIALIZED}")
foreach(check heads_parity onnx_backbone)
  add_test(NAME reference.${check}
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/experiments/reference_test.sh ${check} $<TARGET_FILE:g2p> ${PROJECT_SOURCE_DIR})
endforeach()
# Diffusion Policy's UNet against PyTorch's transcription of the original, weights by name.
add_executable(unet_parity reference/unet_parity.cc)
target_link_libraries(unet_parity PRIVATE g2p_learners)
target_include_directories(unet_parity PRIVATE ${PROJECT_SOURCE_DIR})
add_test(NAME reference.unet_parity
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/experiments/reference_test.sh unet_parity $<TARGET_FILE:unet_parity> ${PROJECT_SOURCE_DIR})
# The SmolVLA-like model against the PyTorch transcription the speed comparison runs.
add_executable(vla_parity reference/vla_parity.cc)
target_link_libraries(vla_parity PRIVATE g2p_learners)
target_include_directories(vla_parity PRIVATE ${PROJECT_SOURCE_DIR})
add_test(NAME reference.vla_parity
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/experiments/reference_test.sh vla_parity $<TARGET_FILE:vla_parity> ${PROJECT_SOURCE_DIR})
# The fuzz targets' seeds and kept inputs, replayed without libFuzzer (tests/fuzz, docs/reliability.md).
add_subdirectory(fuzz)
add_test(NAME fuzz.replay
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/fuzz/replay_test.sh $<TARGET_FILE:fuzz_replay> ${PROJECT_SOURCE_DIR})
# g2p's demos read by robomimic's and LIBERO's rules, and LIBERO's published layout trained on.
add_test(NAME io.dataset_interop
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/experiments/dataset_interop_test.py $<TARGET_FILE:g2p>)
# The README's status table is what scripts/status_table.py generates from results/.
add_test(NAME docs.status_table COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/scripts/status_table.py --check ${PROJECT_SOURCE_DIR}/README.md)
# Every number in results/'s hand-written tables is in the generated files the README cites; the
# check itself, on a small tree it must pass and trees it must fail.
add_test(NAME docs.result_numbers COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/scripts/check_result_numbers.py ${PROJECT_SOURCE_DIR})
add_test(NAME docs.result_numbers_check COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/docs/result_numbers_test.py ${PROJECT_SOURCE_DIR})
# docs/adding_a_learner.md followed step by step: its learner, built against this build folder,
# registers, passes the conformance suite, trains and is evaluated.
add_test(NAME docs.adding_a_learner
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/docs/adding_a_learner_test.py ${PROJECT_SOURCE_DIR} ${PROJECT_BINARY_DIR})
# The size budget: no function outside tests/ over 80 lines (docs/design.md).
add_test(NAME style.function_lengths COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/scripts/function_lengths.py ${PROJECT_SOURCE_DIR})
# Every relative link in the Markdown files resolves.
add_test(NAME docs.relative_links COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/scripts/check_links.py ${PROJECT_SOURCE_DIR})
# The command-line tests exit 77 when a check was skipped (tests/experiments/lib.sh): ctest then
# reports the test as skipped, never as passed.
set_tests_properties(cli.exit_codes_and_messages io.hostile_inputs io.kill_campaign registry.run_resume_fail_report kitchen.play_recordings gameplay.extract_labels tasks.demos_and_eval
                     affordance.features_pretrain_eval reference.heads_parity reference.onnx_backbone reference.unet_parity
                     reference.vla_parity registry.slurm_backend tune.probe_local_global_resume
                     PROPERTIES SKIP_RETURN_CODE 77)
