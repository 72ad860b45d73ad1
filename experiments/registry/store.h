// The results store: STORE/NAME/{config.ini, experiment.json} and one folder per grid cell,
// STORE/NAME/cells/TASK/LEARNER/VARIANT/nN/seedS/{config.ini, result.json, train → , eval → },
// the arrows being links to the cell's content-addressed stage directories (STORE/stages/…). A
// view of NAME written by another configuration is kept as STORE/NAME@CONFIG_HASH.
#pragma once

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "experiments/registry/experiment.h"
#include "experiments/registry/plan.h"
#include "experiments/registry/runner.h"

namespace g2p::registry {

// Writes the experiment's index and its cells' results (atomically, file by file). Returns the
// folder an earlier view of another configuration was moved to ("" if none).
std::string WriteResults(const Experiment& e, const Plan& plan, const RunReport& report, const std::string& store);

// Experiments in the store (folders holding experiment.json), by name.
std::vector<std::string> ListExperiments(const std::string& store);
// STORE/NAME/experiment.json, validated; an error names the file and what is wrong.
nlohmann::json ReadExperimentIndex(const std::string& store, const std::string& name);

}  // namespace g2p::registry
