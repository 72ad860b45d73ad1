// `g2p probe`: do a backbone's frozen features tell an object's yaw or place? A linear probe of a
// demos feature cache against the demos it was made from (experiments/affordance/feature_probe.h).
#include <iostream>
#include <nlohmann/json.hpp>

#include "experiments/affordance/feature_probe.h"
#include "experiments/cli/command.h"
#include "experiments/cli/options.h"

namespace g2p::cli {
namespace {

struct ProbeArgs {
  std::string cache, demos, frames = "first";
  affordance::ProbeOptions o;
  bool json = false;
};

void DeclareProbe(OptionBinder& b, ProbeArgs& a) {
  b.Required("cache", &a.cache, "a demos feature cache (g2p features --demos DEMOS.h5 --lookback 200)")
      .Required("demos", &a.demos, "the demos file the cache was made from")
      .Add("target", &a.o.target, "yaw (the object's turn about the vertical) or position (its x, y on the table)")
      .Add("symmetry", &a.o.symmetry, "yaw: turns that look alike (2: a box under a parallel grip)")
      .Add("folds", &a.o.folds, "cross-validation folds, by demo")
      .Add("object", &a.o.object, "the object's index in `states` (-1: the one nearest the hand at most first closes)")
      .Add("frames", &a.frames, "first (each demo's earliest cached frame, the hand not yet turned) or all")
      .Flag("json", &a.json, "print JSON instead of the lines")
      .Positional("cache", 1)
      .Positional("demos", 1);
}

int RunProbe(const ProbeArgs& given, const GivenOptions&) {
  ProbeArgs a = given;
  if (a.frames != "first" && a.frames != "all")
    throw UsageError("--frames must be first or all, got '" + a.frames + "'");
  if (a.o.target != "yaw" && a.o.target != "position")
    throw UsageError("--target must be yaw or position, got '" + a.o.target + "'");
  a.o.first_frames = a.frames == "first";
  const affordance::ProbeResult r = affordance::ProbeFeatures(a.cache, a.demos, a.o);
  if (!a.json) {
    std::cout << affordance::ProbeText(r, a.o, a.cache);
    return 0;
  }
  nlohmann::json lines = nlohmann::json::array();
  for (const auto& l : r.lines)
    lines.push_back({{"pooling", l.pooling}, {"dims", l.dims}, {"median", l.median}, {"under_10", l.under_10}});
  std::cout << nlohmann::json{{"cache", a.cache},
                              {"backbone", r.backbone},
                              {"object", r.object},
                              {"frames", r.frames},
                              {"demos", r.demos},
                              {"target", a.o.target},
                              {"unit", a.o.target == "position" ? "mm" : "degrees"},
                              {"lines", lines}}
                   .dump(2)
            << "\n";
  return 0;
}

}  // namespace

Command ProbeCommand() {
  return BoundCommand<ProbeArgs>("probe",
                                 "a linear probe: do a demos feature cache's features tell the object's yaw or place?",
                                 DeclareProbe, RunProbe);
}

G2P_REGISTER_COMMANDS(ProbeCommand);

}  // namespace g2p::cli
