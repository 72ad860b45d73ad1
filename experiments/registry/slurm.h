// The registry's Slurm backend: the stages a plan still needs become job arrays on a cluster whose
// nodes share the results store's filesystem. Stages are levelled by their inputs (play, demos →
// extract → features → pretrain → train → eval, as far as each experiment has them); each level's
// stages of one kind are one array (`sbatch --array`, throttled by `%max_running`), whose task i
// runs `g2p run EXPERIMENT … --stage KIND/HASH` for the i-th stage; an array waits for the arrays
// holding its stages' inputs (`--dependency=afterany`: a task whose input failed exits at once,
// refusing to run without it, and its array's other tasks run). A last job (afterany) writes
// the experiment's results and report. Every submission is recorded in STORE/NAME/slurm/ (the
// scripts, submissions.jsonl mapping array tasks to stages, the tasks' logs), which is how a
// re-submission leaves out what is done or still queued and how --status finds Slurm's verdicts.
#pragma once

#include <ostream>
#include <string>
#include <vector>

#include "experiments/registry/experiment.h"
#include "experiments/registry/plan.h"

namespace g2p::registry {

struct SlurmOptions {
  std::string partition, time, mem;  // "" leaves Slurm's default
  int cpus_per_task = 2;
  int max_running = 0;     // array tasks at once per array; 0: no throttle
  bool requeue = true;     // a task warned of its time limit requeues itself (training resumes)
  int warn_seconds = 120;  // how long before the time limit the warning comes
};

// How a cluster task re-creates the experiment's plan: the g2p program and the arguments of
// `g2p run` (absolute paths: the task starts in another process, maybe on another node).
struct Invocation {
  std::string program;
  std::vector<std::string> args;  // run EXPERIMENT [--overlay …] [--set …] --store STORE
  std::string workdir;
};

// Submits the stages neither done in the store nor queued or running in Slurm (dry_run: prints the
// scripts instead). Returns the number of stages submitted (or that would be) plus those still
// queued or running: 0 means the store holds all the experiment can get.
int SubmitToSlurm(const Experiment& e, const Plan& plan, const std::string& store, const Invocation& how,
                  const SlurmOptions& o, bool dry_run, std::ostream& out);

// Per stage kind: done / running / pending / failed / not run, from the store, squeue and sacct
// (or scontrol where the cluster keeps no accounting); each failed task with its log and Slurm's
// state and reason. Returns the number of failed stages.
int PrintSlurmStatus(const Experiment& e, const Plan& plan, const std::string& store, std::ostream& out);

}  // namespace g2p::registry
