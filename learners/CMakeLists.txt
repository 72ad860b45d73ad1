# learners: everything that trains. Depends on core only.
add_library(g2p_learners
  affordance/heads.cc
)
target_link_libraries(g2p_learners PUBLIC g2p_core)
