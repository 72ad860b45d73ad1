// The paper's success rates (%), mean ± std over 3 seeds × 50 rollouts, as printed:
//   table3: "Simulation results on LIBERO-Goal" (label tab:exp2_main): learner (by its registered
//           name: act, diffusion, smolvla) → method →
//           demos → task → [mean, std];
//   table4: "Ablation study on key components" (tab:ablation), ACT with 5 demos: variant → task;
//   table2: "Real-world experiment results" (tab:real_world), ACT with 10 demos: successes of 20;
//   table5: "Data quality" (tab:data_quality): (a) label quality, ours / human video (EPIC);
//           (b) behavioural diversity, ours / LIBERO-Spatial / LIBERO-Goal.
// The report's table numbers follow the experiment files (table2.ini is the real-robot
// primitives, table3.ini LIBERO-Goal), whatever a typeset copy numbers them.
#include "experiments/report/paper_values.h"

namespace g2p::report {

const nlohmann::json& PaperValues() {
  static const nlohmann::json values = nlohmann::json::parse(R"json({
  "table3": {
    "act": {
      "target_only": {"5":  {"bottle_on_cabinet": [69.6, 6.2], "cheese_in_bowl": [54.4, 1.7], "bowl_on_plate": [72.4, 7.1]},
                      "50": {"bottle_on_cabinet": [85.2, 1.8], "cheese_in_bowl": [60.4, 5.7], "bowl_on_plate": [81.2, 3.0]}},
      "scratch":     {"5":  {"bottle_on_cabinet": [66.8, 4.1], "cheese_in_bowl": [56.0, 5.5], "bowl_on_plate": [76.0, 4.5]},
                      "50": {"bottle_on_cabinet": [77.6, 3.3], "cheese_in_bowl": [64.4, 5.5], "bowl_on_plate": [79.2, 8.3]}},
      "ours":        {"5":  {"bottle_on_cabinet": [80.0, 6.3], "cheese_in_bowl": [67.6, 3.8], "bowl_on_plate": [81.6, 2.6]},
                      "50": {"bottle_on_cabinet": [83.2, 6.4], "cheese_in_bowl": [69.2, 5.8], "bowl_on_plate": [84.8, 2.7]}}},
    "diffusion": {
      "target_only": {"5":  {"bottle_on_cabinet": [64.8, 3.0], "cheese_in_bowl": [44.4, 1.5], "bowl_on_plate": [78.8, 1.6]},
                      "50": {"bottle_on_cabinet": [76.4, 1.5], "cheese_in_bowl": [64.8, 6.0], "bowl_on_plate": [90.8, 3.7]}},
      "scratch":     {"5":  {"bottle_on_cabinet": [60.8, 6.8], "cheese_in_bowl": [41.2, 4.1], "bowl_on_plate": [78.4, 5.1]},
                      "50": {"bottle_on_cabinet": [75.6, 2.9], "cheese_in_bowl": [58.4, 4.1], "bowl_on_plate": [88.0, 2.2]}},
      "ours":        {"5":  {"bottle_on_cabinet": [73.6, 5.6], "cheese_in_bowl": [53.6, 4.1], "bowl_on_plate": [85.6, 2.9]},
                      "50": {"bottle_on_cabinet": [82.0, 2.8], "cheese_in_bowl": [67.6, 3.4], "bowl_on_plate": [89.2, 3.5]}}},
    "smolvla": {
      "target_only": {"5":  {"bottle_on_cabinet": [67.6, 8.6], "cheese_in_bowl": [52.0, 4.5], "bowl_on_plate": [78.8, 4.6]},
                      "50": {"bottle_on_cabinet": [86.4, 3.8], "cheese_in_bowl": [58.8, 5.2], "bowl_on_plate": [84.4, 4.6]}},
      "scratch":     {"5":  {"bottle_on_cabinet": [72.8, 3.3], "cheese_in_bowl": [51.2, 4.6], "bowl_on_plate": [80.4, 4.6]},
                      "50": {"bottle_on_cabinet": [90.0, 2.0], "cheese_in_bowl": [68.0, 8.2], "bowl_on_plate": [86.0, 4.7]}},
      "ours":        {"5":  {"bottle_on_cabinet": [80.4, 4.6], "cheese_in_bowl": [66.0, 2.8], "bowl_on_plate": [84.4, 4.3]},
                      "50": {"bottle_on_cabinet": [87.2, 3.0], "cheese_in_bowl": [71.6, 5.4], "bowl_on_plate": [91.6, 3.8]}}}
  },
  "table4": {
    "k1":          {"bottle_on_cabinet": [79.6, 4.3], "cheese_in_bowl": [65.6, 4.3], "bowl_on_plate": [77.6, 7.1]},
    "no_contact":  {"bottle_on_cabinet": [75.2, 5.2], "cheese_in_bowl": [54.0, 4.7], "bowl_on_plate": [76.8, 5.4]},
    "no_subgoal":  {"bottle_on_cabinet": [78.0, 3.2], "cheese_in_bowl": [65.2, 3.0], "bowl_on_plate": [76.8, 4.6]},
    "no_pretrain": {"bottle_on_cabinet": [66.8, 4.1], "cheese_in_bowl": [56.0, 5.5], "bowl_on_plate": [76.0, 4.5]},
    "ours":        {"bottle_on_cabinet": [80.0, 6.3], "cheese_in_bowl": [67.6, 3.8], "bowl_on_plate": [81.6, 2.6]}
  },
  "table5": {
    "label_quality": [
      ["signal dropouts /s", "dropouts_per_s", 0.05, 0.48],
      ["L/R label flips (%)", "lr_flip_percent", 0.0, 3.4],
      ["hand coverage (%)", "hand_coverage_percent", 98.8, 91.7],
      ["contact PCK@2 (%)", "contact_pck2_percent", 100.0, 97.5],
      ["manual labels", "manual_labels", 0, 89977]],
    "diversity": [
      ["approach spread", "approach_spread", 0.801, 0.304, 0.353],
      ["unimodal groups", "unimodal_groups", "0/11", "5/10", "5/10"],
      ["occupancy entropy", "occupancy_entropy", 0.81, 0.47, 0.28],
      ["contact chain length", "contact_chain_length", 17.7, 1.04, 0.98]]
  },
  "table2": {
    "target_only": {"pick_place": [10, 20], "pour": [8, 20], "tool_use": [12, 20]},
    "scratch":     {"pick_place": [11, 20], "pour": [8, 20], "tool_use": [9, 20]},
    "ours":        {"pick_place": [14, 20], "pour": [12, 20], "tool_use": [15, 20]}
  }
})json");
  return values;
}

}  // namespace g2p::report
