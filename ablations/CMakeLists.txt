# ablations: the paper's ablations as config overlays on an experiment (k1, no_contact,
# no_subgoal, no_pretrain). Configs only, no code; the experiment registry reads them.
add_library(g2p_ablations INTERFACE)
