// The pre-training loop.
#include "learners/affordance/pretrain.h"

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "core/io/safetensors.h"
#include "core/optim/optimizer.h"
#include "core/random/rng.h"
#include "core/util/check.h"

namespace g2p::affordance {
namespace {

std::map<std::string, Tensor> ModuleTensors(const Module& m) {
  std::map<std::string, Tensor> out;
  for (const auto& [name, p] : m.NamedParameters()) out[name] = p.value();
  return out;
}

void LoadModuleTensors(Module& m, const std::map<std::string, Tensor>& t, const std::string& path) {
  for (auto& [name, p] : m.NamedParameters()) {
    const auto it = t.find(name);
    if (it == t.end()) G2P_FAIL(path, ": tensor '", name, "' missing");
    if (it->second.shape() != p.shape())
      G2P_FAIL(path, ": tensor '", name, "' has shape ", ToString(it->second.shape()), ", expected ",
               ToString(p.shape()));
    std::copy(it->second.data(), it->second.data() + it->second.numel(), p.mutable_value().data());
  }
}

nlohmann::json MetricsJson(const AffordanceMetrics& m) {
  return {{"pck2", m.pck2},
          {"pck4", m.pck4},
          {"pck8", m.pck8},
          {"position_error_m", m.position_error_m},
          {"rotation_error_deg", m.rotation_error_deg},
          {"contacts", m.contacts}};
}

}  // namespace

void SplitByEpisode(const CachedSet& data, double val_fraction, std::vector<int64_t>* train,
                    std::vector<int64_t>* val) {
  std::vector<bool> held(data.episodes.size());
  bool any = false;
  for (size_t e = 0; e < held.size(); ++e) any |= held[e] = IsValidationEpisode(data.episodes[e], val_fraction);
  // Too few episodes for the hash to split: hold out the last one, train on the rest.
  const bool all = std::find(held.begin(), held.end(), false) == held.end();
  if (held.size() > 1 && (!any || all)) {
    std::fill(held.begin(), held.end(), false);
    held.back() = true;
  }
  for (int64_t i = 0; i < data.targets.size(0); ++i)
    (held[static_cast<size_t>(data.targets.data()[i * kTargetColumns + kEpisode])] ? val : train)->push_back(i);
}

PretrainResult Pretrain(const CachedSet& data, const PretrainOptions& o,
                        const std::function<void(const PretrainProgress&)>& progress) {
  PretrainResult result;
  std::vector<int64_t> train, val;
  SplitByEpisode(data, o.val_fraction, &train, &val);
  if (train.empty() || val.empty())
    G2P_FAIL("pre-training needs at least two episodes (one held out for validation); the cache has ",
             data.episodes.size());
  result.train_rows = static_cast<int64_t>(train.size());
  result.val_rows = static_cast<int64_t>(val.size());
  Rng init(o.seed, 1);
  AffordanceHeads heads(data.features.size(1), init);
  Adam opt = AdamW({{"heads", heads.Parameters(), o.lr, o.weight_decay}});
  const Schedule schedule{Schedule::Kind::kWarmupCosine, o.warmup, o.steps};
  const std::string last = o.out + ".last.safetensors", log_path = o.out + ".jsonl";
  int64_t start = 0;
  double best = -1;
  if (std::filesystem::exists(last)) {  // resume
    const SafetensorsFile f = LoadSafetensors(last);
    LoadModuleTensors(heads, f.tensors, last);
    opt.LoadStateTensors(f.tensors);
    start = std::stoll(f.metadata.at("step"));
    best = std::stod(f.metadata.at("best_val_pck8"));
    result.best_step = std::stoll(f.metadata.at("best_step"));
    result.resumed = true;
  }
  std::ofstream log(log_path, start > 0 ? std::ios::app : std::ios::trunc);
  const auto t0 = std::chrono::steady_clock::now();
  PretrainProgress p;
  p.steps = o.steps;
  for (int64_t step = start; step < o.steps; ++step) {
    Rng rng(o.seed, 1000 + static_cast<uint64_t>(step));  // the batch depends on (seed, step) only
    std::vector<int64_t> rows(o.batch);
    for (auto& r : rows) r = train[static_cast<size_t>(rng.Integer(0, static_cast<int64_t>(train.size())))];
    const LossTerms loss = AffordanceLoss(heads(Var(GatherFeatures(data.features, rows))),
                                          GatherTargets(data.targets, rows, o.sigma_cells));
    opt.ZeroGrad();
    loss.total.Backward();
    ClipGradNorm(heads.Parameters(), 1.0);
    opt.SetLrFactor(schedule.Factor(step));
    opt.Step();
    p.step = step + 1;
    p.loss = loss.total.value().data()[0];
    p.heatmap = loss.heatmap.value().data()[0];
    p.coord = loss.coord.value().data()[0];
    p.position = loss.position.value().data()[0];
    p.rotation = loss.rotation.value().data()[0];
    p.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    const bool evaluate = p.step % o.eval_every == 0 || p.step == o.steps;
    nlohmann::json line = {{"step", p.step},
                           {"loss", p.loss},
                           {"heatmap", p.heatmap},
                           {"coord", p.coord},
                           {"position", p.position},
                           {"rotation", p.rotation},
                           {"lr_factor", schedule.Factor(step)}};
    if (evaluate) {
      const AffordanceMetrics m = Evaluate(heads, data.features, data.targets, val);
      p.val_pck8 = m.pck8;
      line["val"] = MetricsJson(m);
      if (m.pck8 > best) {
        best = m.pck8;
        result.best = m;
        result.best_step = p.step;
        SaveModule(heads, o.out, StorageType::kF32,
                   {{"step", std::to_string(p.step)},
                    {"val_pck8", std::to_string(m.pck8)},
                    {"channels", std::to_string(data.features.size(1))}});
      }
      std::map<std::string, Tensor> state = ModuleTensors(heads);
      for (auto& [k, v] : opt.StateTensors()) state[k] = v;
      SaveSafetensors(last, state, StorageType::kF32,
                      {{"step", std::to_string(p.step)},
                       {"best_val_pck8", std::to_string(best)},
                       {"best_step", std::to_string(result.best_step)}});
    }
    log << line.dump() << "\n" << std::flush;
    if (progress) progress(p);
  }
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  result.samples_per_s = seconds > 0 ? (o.steps - start) * o.batch / seconds : 0;
  if (result.resumed && result.best.contacts == 0) {  // the best was found before the restart
    AffordanceHeads kept(data.features.size(1), init);
    LoadModule(kept, o.out);
    result.best = Evaluate(kept, data.features, data.targets, val);
  }
  return result;
}

}  // namespace g2p::affordance
