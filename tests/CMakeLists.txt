# GoogleTest suites, one executable per source folder; tests/ mirrors the tree.
find_package(GTest REQUIRED)
include(GoogleTest)

function(g2p_test name)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE g2p_core GTest::gtest_main)
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR})
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60)
endfunction()

g2p_test(core_tests
  core/gradcheck_ops_test.cc
)
