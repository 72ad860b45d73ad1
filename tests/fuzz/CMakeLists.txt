# The fuzz harness: the readers' targets (targets.cc) and fuzz_replay, which every build has (the
# suite replays the seeds and every kept input with it); with G2P_FUZZ (clang), the libFuzzer
# executable fuzz_readers, G2P_FUZZ_TARGET naming its target (scripts/fuzz.sh runs each).
add_library(g2p_fuzz_targets STATIC targets.cc experiment_targets.cc)
# The experiment file, the store's results and the feature cache are read by the experiments and
# learners libraries; their loaders validate learner keys against the registered learners.
target_link_libraries(g2p_fuzz_targets PUBLIC g2p_data g2p_experiments PRIVATE nlohmann_json::nlohmann_json)
target_include_directories(g2p_fuzz_targets PUBLIC ${PROJECT_SOURCE_DIR})
target_compile_definitions(g2p_fuzz_targets PRIVATE G2P_SOURCE_DIR="${PROJECT_SOURCE_DIR}")  # the experiment seeds
add_executable(fuzz_replay replay_main.cc)
target_link_libraries(fuzz_replay PRIVATE g2p_fuzz_targets)
if(G2P_FUZZ)
  add_executable(fuzz_readers libfuzzer_main.cc)
  target_link_libraries(fuzz_readers PRIVATE g2p_fuzz_targets)
  target_link_options(fuzz_readers PRIVATE -fsanitize=fuzzer)
endif()
