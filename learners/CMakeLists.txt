# learners: everything that trains. Depends on core only.
add_library(g2p_learners
  affordance/heads.cc affordance/feature_cache.cc affordance/evaluate.cc affordance/pretrain.cc
)
target_link_libraries(g2p_learners PUBLIC g2p_core PRIVATE nlohmann_json::nlohmann_json)
