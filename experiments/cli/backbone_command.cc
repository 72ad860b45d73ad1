// `g2p backbone train`: the learned frozen backbone, trained on rendered random scenes of the
// asset library (experiments/backbone/, learners/backbone/); its weights load as `learned:OUT`.
#include <cstdio>

#include "core/io/output_lock.h"
#include "experiments/backbone/scene_batches.h"
#include "experiments/cli/command.h"
#include "experiments/cli/options.h"

namespace g2p::cli {
namespace {

struct BackboneArgs {
  std::optional<std::string> action, out;
  std::vector<std::string> set;
  int num = 16;
  uint64_t seed = 0;
};

void DeclareBackbone(OptionBinder& o, BackboneArgs& a) {
  o.Maybe("action", &a.action, "train, or scenes (pictures of the training scenes)")
      .Maybe("out", &a.out, "weights (.safetensors; OUT.last.safetensors and OUT.jsonl beside it)")
      .Repeated("set", &a.set, "train: key=value of the training config (widths, blocks, steps, batch, lr, seed, …)")
      .Add("num", &a.num, "scenes: how many")
      .Add("seed", &a.seed, "scenes: the stream's seed")
      .Positional("action", 1);
}

int RunBackbone(const BackboneArgs& a, const GivenOptions&) {
  if (!a.action) throw UsageError("--action is required (train or scenes)");
  const std::string& action = *a.action;
  if (!a.out)
    throw UsageError(std::string("--out is required") + (action == "scenes" ? " (a folder for the pictures)" : ""));
  if (action == "scenes") {
    const std::string& out = *a.out;
    const int n = backbone::WriteScenePictures(a.seed, a.num, out);
    std::printf("%s: %d random scenes (image | class mask)\n", out.c_str(), n);
    return 0;
  }
  if (action != "train") throw UsageError("g2p backbone: unknown action '" + action + "', expected train or scenes");
  backbone::TrainOptions o;
  ConfigSchema schema = backbone::TrainSchema(o);
  for (const Setting& s : SettingsOf(a.set)) schema.Set(s.key, s.value, s.where);
  o.out = *a.out;
  o.classes = backbone::SceneClassCount();
  o.first_object = backbone::FirstObjectSceneClass();
  const OutputLock lock = FileOutput(o.out, "out");
  const backbone::TrainResult r =
      backbone::Train(o, backbone::SceneBatches(o.seed), [](const backbone::TrainProgress& p) {
        if (p.step % 10 != 0 && p.step != p.steps) return;
        char line[200];
        std::snprintf(
            line, sizeof line,
            "backbone: step %lld/%lld  loss %.3f (classes %.3f, depth %.3f, edges %.3f)  val objects %s  ETA %.0f s ",
            static_cast<long long>(p.step), static_cast<long long>(p.steps), p.loss, p.classes, p.depth, p.boundary,
            p.val_object_accuracy < 0 ? "-" : (std::to_string(100 * p.val_object_accuracy).substr(0, 4) + "%").c_str(),
            p.seconds / p.step * (p.steps - p.step));
        ShowProgress(line);
      });
  EndProgress();
  std::printf(
      "%s: %lld validation scenes: sub-cell class accuracy %.1f%%, on objects %.1f%%, |log-depth error| %.3f, "
      "boundary BCE %.3f; %.1f images/s%s\n",
      o.out.c_str(), static_cast<long long>(r.val.images), 100 * r.val.class_accuracy, 100 * r.val.object_accuracy,
      r.val.depth_error, r.val.boundary_bce, r.images_per_s, r.resumed ? " (resumed)" : "");
  return 0;
}

Command BackboneCommand() {
  return BoundCommand<BackboneArgs>(
      "backbone", "train the learned frozen backbone on rendered random scenes (weights for learned:OUT)",
      DeclareBackbone, RunBackbone);
}

}  // namespace

G2P_REGISTER_COMMANDS(BackboneCommand);

}  // namespace g2p::cli
