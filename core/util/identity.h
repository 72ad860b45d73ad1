// A run identity kept as JSON (a feature cache's settings) compared as a training's keys are: as
// canonical "key=value" lines (nested objects' keys joined by '.', arrays and scalars as their
// JSON text, strings bare), so a refusal names the fields that differ rather than printing both.
#pragma once

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace g2p {

std::string CanonicalOfJson(const nlohmann::json& identity);
// "stride: 2 here, 3 there" for each field that differs (CanonicalDifferences); empty when equal.
std::vector<std::string> JsonIdentityDifferences(const nlohmann::json& here, const nlohmann::json& there);

}  // namespace g2p
