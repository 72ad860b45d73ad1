// The data-level analysis (the paper's Table V) as a function: label quality of gameplay
// recordings and the behavioural diversity of gameplay beside scripted demos, as the JSON that
// `g2p analyze --json` prints and the registry's analyze stage stores.
#pragma once

#include <functional>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace g2p::pipeline {

// {"gameplay": {recordings, minutes, dropouts_per_s, lr_flip_percent, hand_coverage_percent,
//   contact_pck2_percent (null without /truth), manual_labels, diversity{…}},
//  "demos": {files, demos, diversity{approach_spread, unimodal_groups, groups, small_groups,
//   occupancy_entropy, contact_chain_length}}}
nlohmann::json AnalyzeData(const std::vector<std::string>& recordings, const std::vector<std::string>& demo_files,
                           const std::function<void(int done, int total)>& progress = {});

}  // namespace g2p::pipeline
