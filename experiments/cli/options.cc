// The schema's keys as command-line options.
#include "experiments/cli/options.h"

#include <algorithm>

#include "core/util/check.h"

namespace g2p::cli {

OptionBinder& OptionBinder::Schema(ConfigSchema* schema, const std::vector<std::string>& keys) {
  for (const ConfigSchema::Key& k : schema->keys()) {
    if (!keys.empty() && std::find(keys.begin(), keys.end(), k.name) == keys.end()) continue;
    std::string option = k.name;
    std::replace(option.begin(), option.end(), '_', '-');
    // Set once parsed (SetGiven), and only when given: a default is never re-parsed from its text.
    d_.add_options()(option.c_str(), po::value<std::string>()->default_value(k.default_value), k.help.c_str());
    schema_options_.push_back({option, k.name, schema});
  }
  return *this;
}

void OptionBinder::SetGiven(const po::variables_map& vm, const std::vector<SchemaOption>& options) {
  for (const SchemaOption& o : options) {
    if (!vm.count(o.option) || vm[o.option].defaulted()) continue;
    try {  // the binder's own read: a schema option is text, for its schema to parse
      o.schema->Set(o.key, vm[o.option].as<std::string>(), "--" + o.option);
    } catch (const Error& e) {
      throw UsageError(e.what());
    }
  }
}

}  // namespace g2p::cli
