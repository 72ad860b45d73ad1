# learners: everything that trains, one folder per learner (learners/NAME/*.cc, found by the glob
# below: adding a learner touches only its folder) plus the shared pieces (affordance/, policy/).
# Depends on core only.
file(GLOB learner_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*/*.cc)
add_library(g2p_learners ${learner_sources})
target_link_libraries(g2p_learners PUBLIC g2p_data PRIVATE Eigen3::Eigen nlohmann_json::nlohmann_json)
# Learners register themselves (G2P_REGISTER_LEARNER) from objects nothing else references; a
# static library would drop them at link time. Everything links the library through this
# target, which keeps every object.
add_library(g2p_learners_whole INTERFACE)
target_link_libraries(g2p_learners_whole INTERFACE "$<LINK_LIBRARY:WHOLE_ARCHIVE,g2p_learners>")
