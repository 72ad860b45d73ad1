// The backbone registry: the kinds core provides (embedded, learned, npy) and the lookup by spec;
// the base class's default for backbones that hold no rows.
#include "core/data/backbone/backbone.h"
#include "core/data/backbone/scene_cnn.h"
#include "core/util/check.h"

namespace g2p {
namespace {

void RefuseOptions(const std::string& kind, const BackboneOptions& options) {
  if (!options.empty()) G2P_FAIL("backbone '", kind, "' takes no options, got '", options.begin()->first, "'");
}

void AddBuiltins(Registry<BackboneFactory>& r) {
  r.Add("embedded", [](const std::string& argument, const BackboneOptions& options) {
    if (!argument.empty()) G2P_FAIL("backbone 'embedded' takes no argument, got 'embedded:", argument, "'");
    RefuseOptions("embedded", options);
    return MakeEmbeddedBackbone();
  });
  r.Add("learned", [](const std::string& argument, const BackboneOptions& options) {
    RefuseOptions("learned", options);
    return MakeLearnedBackbone(argument);
  });
  r.Add("npy", [](const std::string& argument, const BackboneOptions& options) -> std::unique_ptr<Backbone> {
    if (argument.empty()) G2P_FAIL("backbone 'npy' needs a file: npy:FEATURES.npy");
    RefuseOptions("npy", options);
    return std::make_unique<PrecomputedBackbone>(argument);
  });
}

}  // namespace

const float* Backbone::Row(int64_t) const {
  G2P_FAIL(name(), ": computes features from images; it holds no rows");
}

Registry<BackboneFactory>& Backbones() {
  static Registry<BackboneFactory> registry("backbone");
  static const bool builtins = (AddBuiltins(registry), true);
  (void)builtins;
  return registry;
}

std::unique_ptr<Backbone> MakeBackbone(const std::string& spec, const BackboneOptions& options) {
  const size_t colon = spec.find(':');
  const std::string kind = spec.substr(0, colon), argument = colon == std::string::npos ? "" : spec.substr(colon + 1);
  return Backbones().Get(kind)(argument, options);
}

}  // namespace g2p
