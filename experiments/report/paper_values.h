// The paper's reported numbers, kept as data (paper_values.cc) so the report can put ours beside
// them; never used to compute, tune or check anything of ours.
#pragma once

#include <nlohmann/json.hpp>

namespace g2p::report {

// {"table2": …, "table3": …, "table4": …}: see paper_values.cc for the layout and the citations.
const nlohmann::json& PaperValues();

}  // namespace g2p::report
