// `g2p learners`: the registered learners, and with --keys their config keys, defaults and help.
#include <cstdio>

#include "experiments/cli/command.h"
#include "learners/policy/learner.h"

namespace g2p::cli {
namespace {

void PrintKeys(learners::Learner& learner) {
  for (const auto& k : learner.config().keys())
    std::printf("    %-24s %-12s %s (%s%s)\n", k.name.c_str(), k.default_value.c_str(), k.help.c_str(), k.type.c_str(),
                k.inference ? "; inference-time: g2p eval --set can change it" : "");
}

int RunLearners(const po::variables_map& vm) {
  const auto& entries = learners::Learners().entries();
  const std::string only = vm["learner"].as<std::string>();
  if (!only.empty()) learners::Learners().Get(only);  // an unknown name is a usage error
  if (entries.empty()) std::printf("no learners registered\n");
  for (const auto& [name, entry] : entries) {
    if (!only.empty() && name != only) continue;
    std::printf("%-10s %s\n", name.c_str(), entry.summary.c_str());
    if (vm.count("keys")) PrintKeys(*entry.make());
  }
  return 0;
}

Command LearnersCommand() {
  return {"learners", "the registered policy learners (and their config keys with --keys)",
          [](po::options_description& d, po::positional_options_description& p) {
            d.add_options()("learner", po::value<std::string>()->default_value(""), "show only this learner")(
                "keys", "list each learner's config keys with defaults and help");
            p.add("learner", 1);
          },
          RunLearners};
}

}  // namespace

G2P_REGISTER_COMMANDS(LearnersCommand);

}  // namespace g2p::cli
