// The pre-trained prior's evaluation (the registry's `prior` stage): the contact and sub-goal heads
// pre-trained on gameplay with and without domain randomisation, beside random initialisation,
// the image centre and the object centroid, on held-out game episodes and on the task replicas'
// frames before each grasp, with overlay pictures of both.
#pragma once

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "core/data/backbone/backbone.h"

namespace g2p::pipeline {

struct PriorInputs {
  std::string heads_dr, heads_plain;    // the two pre-trainings' heads.safetensors
  std::string game_cache;               // the plain (no DR) gameplay feature cache
  std::vector<std::string> task_demos;  // demos.h5 of each task replica evaluated on
  std::string out;                      // the task replicas' feature cache and overlays/ go here
  double val_fraction = 0.2;            // the pre-training's held-out episodes
  uint64_t seed = 0;                    // the pre-training's: the random heads use seed + 1
};

// {"rows": {NAME: {game_pck2, game_pck4, game_pck8, tasks_pck2, …, and for the heads k,
//   game_topk_pck8, tasks_topk_pck8, subgoal_position_error_m, subgoal_rotation_error_deg}},
//  "order": [row names], "samples": {game_val, tasks}, "overlays": {game: [...], tasks: [...]}}
// Rows: "pre-trained, DR", "pre-trained, no DR", "random init", "image centre" and, when the
// frames have object centroids, "object centroid".
nlohmann::json EvaluatePrior(const Backbone& backbone, const PriorInputs& in);

// The result's table as Markdown (contact PCK@2/4/8 on both sets, the heads' sub-goal errors).
std::string PriorMarkdown(const nlohmann::json& result);

}  // namespace g2p::pipeline
