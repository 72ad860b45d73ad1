// Checkpoints of anything that trains: a module's parameters and buffers, optionally the
// optimiser's state, and metadata that says what made them (the learner, its config as
// canonical text, the config hash, the step), in one safetensors file.
//
// Loading checks identity before it copies anything: a checkpoint of another learner is
// refused naming the file and both names; a tensor of another shape is refused naming the
// file and the tensor (Module::LoadState). Resuming compares config hashes (ResumeCheck).
#pragma once

#include <cstdint>
#include <map>
#include <optional>
#include <string>

namespace g2p {

class Module;
class Optimizer;

struct CheckpointInfo {
  std::string learner;      // "act", "affordance", … (metadata g2p.learner)
  std::string config;       // the run's ConfigSchema::Canonical() (g2p.config)
  // The run's identity (g2p.config_hash): HashHex(config) unless the run sets it, as a policy
  // that names its pre-trained heads by content rather than by path does (RunIdentity).
  std::string config_hash;
  int64_t step = 0;         // optimiser steps taken (g2p.step)
  std::map<std::string, std::string> extra;  // anything else a learner records
};

// `info.config_hash`, or HashHex(info.config) when that is empty.
std::string IdentityHash(const CheckpointInfo& info);

// Writes atomically. Optimiser state is stored under its own names ("adam.0.3.m", …).
void SaveCheckpoint(const std::string& path, const Module& module, const Optimizer* optimizer,
                    const CheckpointInfo& info);

// Reads the metadata only (no tensors are copied anywhere).
CheckpointInfo ReadCheckpointInfo(const std::string& path);

// Loads parameters, buffers and (when given) the optimiser state. `learner` non-empty: the
// checkpoint must have been written by that learner.
CheckpointInfo LoadCheckpoint(const std::string& path, Module& module, Optimizer* optimizer,
                              const std::string& learner);

// Throws unless `stored` was written by the same run as `run`: same learner and identity hash.
// The message names `what_differs` ("lr: 0.5 here, 0.001 there").
void CheckSameRun(const std::string& path, const CheckpointInfo& stored, const CheckpointInfo& run,
                  const std::string& what_differs);

// The resume step of every training loop: nothing when `path` does not exist; otherwise refuses
// it unless it holds the same run (CheckSameRun against `run`, listing the keys whose canonical
// text differs), then loads the module's and optimiser's state and returns what was stored.
std::optional<CheckpointInfo> ResumeSameRun(const std::string& path, Module& module, Optimizer* optimizer,
                                            const CheckpointInfo& run);

}  // namespace g2p
