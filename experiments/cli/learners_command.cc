// `g2p learners`: the registered learners, and with --keys their config keys, defaults and help.
#include <cstdio>

#include "experiments/cli/command.h"
#include "experiments/cli/options.h"
#include "learners/policy/learner.h"

namespace g2p::cli {
namespace {

void PrintKeys(learners::Learner& learner) {
  for (const auto& k : learner.config().keys())
    std::printf("    %-24s %-12s %s (%s%s)\n", k.name.c_str(), k.default_value.c_str(), k.help.c_str(), k.type.c_str(),
                k.inference ? "; inference-time: g2p eval --set can change it" : "");
}

struct LearnersArgs {
  std::string learner;
  bool keys = false;
};

void DeclareLearners(OptionBinder& o, LearnersArgs& a) {
  o.Add("learner", &a.learner, "show only this learner")
      .Flag("keys", &a.keys, "list each learner's config keys with defaults and help")
      .Positional("learner", 1);
}

int RunLearners(const LearnersArgs& a, const GivenOptions&) {
  const auto& entries = learners::Learners().entries();
  const std::string& only = a.learner;
  if (!only.empty()) learners::Learners().Get(only);  // an unknown name is a usage error
  if (entries.empty()) std::printf("no learners registered\n");
  for (const auto& [name, entry] : entries) {
    if (!only.empty() && name != only) continue;
    std::printf("%-10s %s\n", name.c_str(), entry.summary.c_str());
    if (a.keys) PrintKeys(*entry.make());
  }
  return 0;
}

Command LearnersCommand() {
  return BoundCommand<LearnersArgs>("learners", "the registered policy learners (and their config keys with --keys)",
                                    DeclareLearners, RunLearners);
}

}  // namespace

G2P_REGISTER_COMMANDS(LearnersCommand);

}  // namespace g2p::cli
