// Checkpoint files: module state + optimiser state + identity metadata.
#include "core/nn/checkpoint.h"

#include <filesystem>

#include "core/io/safetensors.h"
#include "core/nn/module.h"
#include "core/optim/optimizer.h"
#include "core/util/check.h"
#include "core/util/config.h"
#include "core/util/hash.h"
#include "core/util/registry.h"

namespace g2p {
namespace {

constexpr const char* kLearner = "g2p.learner";
constexpr const char* kConfig = "g2p.config";
constexpr const char* kHash = "g2p.config_hash";
constexpr const char* kStep = "g2p.step";

CheckpointInfo InfoFrom(const std::map<std::string, std::string>& metadata, const std::string& path) {
  CheckpointInfo info;
  for (const auto& [k, v] : metadata) {
    if (k == kLearner) info.learner = v;
    else if (k == kConfig) info.config = v;
    else if (k == kHash) info.config_hash = v;
    else if (k == kStep) {
      try {
        info.step = std::stoll(v);
      } catch (const std::exception&) {
        G2P_FAIL(path, ": metadata ", kStep, " is '", v, "', expected a whole number");
      }
    } else info.extra[k] = v;
  }
  return info;
}

}  // namespace

std::string IdentityHash(const CheckpointInfo& info) {
  return info.config_hash.empty() ? HashHex(info.config) : info.config_hash;
}

void SaveCheckpoint(const std::string& path, const Module& module, const Optimizer* optimizer,
                    const CheckpointInfo& info) {
  std::map<std::string, Tensor> tensors = module.State();
  if (optimizer)
    for (auto& [k, v] : optimizer->StateTensors()) {
      G2P_CHECK(!tensors.count(k), "optimiser state name collides with a module tensor", k);
      tensors[k] = v;
    }
  std::map<std::string, std::string> metadata = info.extra;
  metadata[kLearner] = info.learner;
  metadata[kConfig] = info.config;
  metadata[kHash] = IdentityHash(info);
  metadata[kStep] = std::to_string(info.step);
  SaveSafetensors(path, tensors, StorageType::kF32, metadata);
}

CheckpointInfo ReadCheckpointInfo(const std::string& path) {
  return InfoFrom(LoadSafetensors(path).metadata, path);
}

CheckpointInfo LoadCheckpoint(const std::string& path, Module& module, Optimizer* optimizer,
                              const std::string& learner) {
  const SafetensorsFile f = LoadSafetensors(path);
  const CheckpointInfo info = InfoFrom(f.metadata, path);
  if (!learner.empty() && info.learner != learner)
    G2P_FAIL(path, ": a checkpoint of ", info.learner.empty() ? "an unnamed model" : "learner '" + info.learner + "'",
             ", not of '", learner, "'");
  module.LoadState(f.tensors, path);
  if (optimizer) optimizer->LoadStateTensors(f.tensors, path);
  return info;
}

void CheckSameRun(const std::string& path, const CheckpointInfo& stored, const CheckpointInfo& run,
                  const std::string& what_differs) {
  if (stored.learner != run.learner)
    G2P_FAIL(path, ": holds a checkpoint of '", stored.learner, "', not of '", run.learner,
             "'; use another output or remove it");
  if (stored.config_hash == IdentityHash(run)) return;
  G2P_FAIL(path, ": holds another run (config ", stored.config_hash, ", this run's is ", IdentityHash(run),
           "); it differs in: ", what_differs, ". Use another output, or remove it to start over");
}

std::optional<CheckpointInfo> ResumeSameRun(const std::string& path, Module& module, Optimizer* optimizer,
                                            const CheckpointInfo& run) {
  if (!std::filesystem::exists(path)) return std::nullopt;
  const CheckpointInfo stored = ReadCheckpointInfo(path);
  CheckSameRun(path, stored, run, JoinNames(CanonicalDifferences(run.config, stored.config), "; "));
  return LoadCheckpoint(path, module, optimizer, run.learner);
}

}  // namespace g2p
