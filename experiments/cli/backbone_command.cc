// `g2p backbone train`: the learned frozen backbone, trained on rendered random scenes of the
// asset library (experiments/backbone/, learners/backbone/); its weights load as `learned:OUT`.
#include <cstdio>

#include "core/io/output_lock.h"
#include "experiments/backbone/scene_batches.h"
#include "experiments/cli/command.h"

namespace g2p::cli {
namespace {

int RunBackbone(const po::variables_map& vm) {
  const std::string action = Required<std::string>(vm, "action", "(train or scenes)");
  if (action == "scenes") {
    const std::string out = Required<std::string>(vm, "out", "(a folder for the pictures)");
    const int n = backbone::WriteScenePictures(vm["seed"].as<uint64_t>(), vm["num"].as<int>(), out);
    std::printf("%s: %d random scenes (image | class mask)\n", out.c_str(), n);
    return 0;
  }
  if (action != "train") throw UsageError("g2p backbone: unknown action '" + action + "', expected train or scenes");
  backbone::TrainOptions o;
  ConfigSchema schema = backbone::TrainSchema(o);
  for (const Setting& s : Settings(vm)) schema.Set(s.key, s.value, s.where);
  o.out = Required<std::string>(vm, "out");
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
  return {"backbone", "train the learned frozen backbone on rendered random scenes (weights for learned:OUT)",
          [](po::options_description& d, po::positional_options_description& p) {
            d.add_options()("action", po::value<std::string>(), "train, or scenes (pictures of the training scenes)")(
                "out", po::value<std::string>(),
                "weights (.safetensors; OUT.last.safetensors and OUT.jsonl beside it)")(
                "set", po::value<std::vector<std::string>>()->multitoken(),
                "train: key=value of the training config (widths, blocks, steps, batch, lr, seed, …)")(
                "num", po::value<int>()->default_value(16), "scenes: how many")(
                "seed", po::value<uint64_t>()->default_value(0), "scenes: the stream's seed");
            p.add("action", 1);
          },
          RunBackbone};
}

}  // namespace

G2P_REGISTER_COMMANDS(BackboneCommand);

}  // namespace g2p::cli
