# The fuzz harness: the readers' targets (targets.cc) and fuzz_replay, which every build has (the
# suite replays the seeds and every kept input with it); with G2P_FUZZ (clang), one libFuzzer
# executable per target, fuzz_TARGET (scripts/fuzz.sh runs them).
add_library(g2p_fuzz_targets STATIC targets.cc)
target_link_libraries(g2p_fuzz_targets PUBLIC g2p_data)
target_include_directories(g2p_fuzz_targets PUBLIC ${PROJECT_SOURCE_DIR})
add_executable(fuzz_replay replay_main.cc)
target_link_libraries(fuzz_replay PRIVATE g2p_fuzz_targets)
if(G2P_FUZZ)
  foreach(target npy safetensors demos recording labels)
    add_executable(fuzz_${target} libfuzzer_main.cc)
    target_compile_definitions(fuzz_${target} PRIVATE G2P_FUZZ_TARGET="${target}")
    target_link_libraries(fuzz_${target} PRIVATE g2p_fuzz_targets)
    target_link_options(fuzz_${target} PRIVATE -fsanitize=fuzzer)
  endforeach()
endif()
