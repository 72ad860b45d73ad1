#include "learners/policy/method.h"

#include <algorithm>

#include "core/io/file_hash.h"
#include "core/util/check.h"
#include "core/util/hash.h"
#include "core/util/text.h"
#include "core/util/registry.h"
#include "learners/affordance/pretrain.h"

namespace g2p::learners {

namespace {
constexpr const char* kCheckpointKey = "affordance.checkpoint";
}  // namespace

void AffordanceMethod::Register(ConfigSchema& s) {
  s.Add("method", &name, "target_only, scratch or ours");
  s.Add(kCheckpointKey, &checkpoint, "pre-trained heads (g2p pretrain) for method ours");
  s.Add("affordance.lr_scale", &lr_scale, "the heads' learning rate as a fraction of the policy's");
  s.Add("affordance.freeze", &freeze, "keep the heads fixed instead of fine-tuning them");
  injection.Register(s, "affordance.");
}

void AffordanceMethod::Validate(const std::string& learner) const {
  if (name != "target_only" && name != "scratch" && name != "ours")
    FailUnknownName(learner + " method", name, {"target_only", "scratch", "ours"});
  if (name == "ours" && checkpoint.empty())
    G2P_FAIL(learner, " method 'ours' needs affordance.checkpoint (pre-trained heads from g2p pretrain)");
  if (has_branch() && injection.tokens() == 0)
    G2P_FAIL(learner, " method '", name, "' with neither affordance.contact nor affordance.subgoal injects nothing");
}

void AffordanceMethod::LoadPretrained(affordance::AffordanceInjection* injection) const {
  if (name == "ours") affordance::LoadHeads(injection->heads(), checkpoint);
}

void AffordanceMethod::NameHeadsByContent(CheckpointInfo* run) const {
  if (name != "ours" || checkpoint.empty()) return;
  run->config += "affordance_heads_content_hash=" + FileContentHash(checkpoint) + "\n";
  const std::string path_line = std::string(kCheckpointKey) + "=";
  std::string identity;
  for (const std::string& line : Split(run->config, '\n'))
    if (!line.empty() && line.rfind(path_line, 0) != 0) identity += line + "\n";
  run->config_hash = HashHex(identity);
}

std::vector<ParamGroup> AffordanceMethod::Groups(const Module& model, const affordance::AffordanceInjection* injection,
                                                 double lr, double weight_decay) const {
  std::vector<Var> policy, heads;
  const std::vector<Var> head_params = injection ? injection->heads().Parameters() : std::vector<Var>{};
  for (const Var& p : model.Parameters()) {
    const bool is_head = std::any_of(head_params.begin(), head_params.end(),
                                     [&](const Var& h) { return h.node() == p.node(); });
    (is_head ? heads : policy).push_back(p);
  }
  std::vector<ParamGroup> groups = {{"policy", policy, lr, weight_decay}};
  if (!heads.empty() && !freeze) groups.push_back({"affordance", heads, lr * lr_scale, weight_decay});
  return groups;
}

}  // namespace g2p::learners
