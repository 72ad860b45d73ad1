// Registry<T> and ConfigSchema: the errors users see for wrong names, keys and values; canonical
// text and its differences (what a resume check reports).
#include <gtest/gtest.h>

#include "core/util/config.h"
#include "core/util/find_named.h"
#include "core/util/identity.h"
#include "core/util/registry.h"
#include "tests/testing/errors.h"

namespace g2p {
namespace {

using testing::ErrorOf;

TEST(Registry, UnknownNameSuggestsAndListsInRegistrationOrder) {
  Registry<int> r("learner");
  r.Add("act", 1);
  r.Add("dp", 2);
  r.Add("smolvla", 3);
  EXPECT_EQ(r.Get("dp"), 2);
  EXPECT_EQ(r.Names(), (std::vector<std::string>{"act", "dp", "smolvla"}));
  EXPECT_EQ(ErrorOf([&] { r.Get("akt"); }),
            "unknown learner 'akt'; did you mean 'act'? Available: act, dp, smolvla.");
  EXPECT_EQ(ErrorOf([&] { r.Get("transformer"); }), "unknown learner 'transformer'. Available: act, dp, smolvla.");
  EXPECT_THROW(r.Get("x"), UnknownName);
  EXPECT_NE(ErrorOf([&] { r.Add("dp", 4); }), "") << "a second entry of one name is refused";
}

TEST(Registry, StaticTablesFailTheSameWay) {
  struct Item {
    std::string name;
  };
  const std::vector<Item> items = {{"galley"}, {"island"}};
  EXPECT_EQ(FindNamed(items, "island", "layout").name, "island");
  EXPECT_EQ(ErrorOf([&] { FindNamed(items, "galey", "layout"); }),
            "unknown layout 'galey'; did you mean 'galley'? Available: galley, island.");
}

struct Options {
  int64_t steps = 100;
  double lr = 1e-3;
  bool contact = true;
  std::string backbone = "embedded";
  uint64_t seed = 0;
};

ConfigSchema Schema(Options& o) {
  ConfigSchema s("act");
  s.Add("steps", &o.steps, "optimiser steps");
  s.Add("lr", &o.lr, "learning rate");
  s.Add("affordance.contact", &o.contact, "contact tokens");
  s.Add("backbone", &o.backbone, "image backbone");
  s.Add("seed", &o.seed, "seed");
  return s;
}

TEST(ConfigSchema, SetsTypedFieldsAndDocumentsDefaults) {
  Options o;
  ConfigSchema s = Schema(o);
  s.Set("steps", "250");
  s.SetAssignment("lr=3e-4");
  s.Set("affordance.contact", "false");
  s.Set("backbone", "onnx:m.onnx");
  EXPECT_EQ(o.steps, 250);
  EXPECT_DOUBLE_EQ(o.lr, 3e-4);
  EXPECT_FALSE(o.contact);
  EXPECT_EQ(o.backbone, "onnx:m.onnx");
  EXPECT_EQ(s.keys()[0].default_value, "100");
  EXPECT_EQ(s.keys()[1].default_value, "0.001");
  EXPECT_EQ(s.Get("lr"), "0.0003");
}

TEST(ConfigSchema, RefusesUnknownKeysAndBadValuesNamingWhere) {
  Options o;
  ConfigSchema s = Schema(o);
  EXPECT_EQ(ErrorOf([&] { s.Set("step", "5", "quick.ini:7"); }),
            "quick.ini:7: unknown act key 'step'; did you mean 'steps'? Available: steps, lr, affordance.contact, "
            "backbone, seed.");
  EXPECT_EQ(ErrorOf([&] { s.Set("steps", "5x", "--set"); }), "--set: act key 'steps' expects an integer, got '5x'");
  EXPECT_EQ(ErrorOf([&] { s.Set("lr", "", "--set"); }), "--set: act key 'lr' expects a finite number, got ''");
  EXPECT_EQ(ErrorOf([&] { s.Set("seed", "-1"); }), "act key 'seed' expects a non-negative integer, got '-1'");
  EXPECT_EQ(ErrorOf([&] { s.Set("affordance.contact", "maybe"); }),
            "act key 'affordance.contact' expects true or false, got 'maybe'");
  EXPECT_EQ(ErrorOf([&] { s.SetAssignment("steps"); }), "expected key=value, got 'steps'");
  EXPECT_EQ(o.steps, 100) << "a refused value leaves the field as it was";
}

TEST(ConfigSchema, ListsOfIntegersRoundTripAndBadItemsAreRefused) {
  std::vector<int64_t> dims = {64, 128, 256};
  ConfigSchema s("diffusion");
  s.Add("down_dims", &dims, "UNet widths");
  EXPECT_EQ(s.keys()[0].default_value, "64,128,256");
  s.Set("down_dims", "32, 64");
  EXPECT_EQ(dims, (std::vector<int64_t>{32, 64}));
  EXPECT_EQ(s.Get("down_dims"), "32,64");
  EXPECT_EQ(ErrorOf([&] { s.Set("down_dims", "32,x", "--set"); }),
            "--set: diffusion key 'down_dims' expects a list of integers (a,b,c), got '32,x'");
  EXPECT_EQ(ErrorOf([&] { s.Set("down_dims", ""); }),
            "diffusion key 'down_dims' expects a list of integers (a,b,c), got ''");
  EXPECT_EQ(dims, (std::vector<int64_t>{32, 64})) << "a refused value leaves the field as it was";
}

TEST(ConfigSchema, CanonicalTextIsSortedAndItsDifferencesNamed) {
  Options a, b;
  b.lr = 0.5;
  b.steps = 30;
  const std::string ca = Schema(a).Canonical(), cb = Schema(b).Canonical();
  EXPECT_EQ(ca, "affordance.contact=true\nbackbone=embedded\nlr=0.001\nseed=0\nsteps=100\n");
  EXPECT_TRUE(CanonicalDifferences(ca, ca).empty());
  EXPECT_EQ(CanonicalDifferences(ca, cb),
            (std::vector<std::string>{"lr: 0.001 here, 0.5 there", "steps: 100 here, 30 there"}));
  EXPECT_EQ(CanonicalDifferences("x=1\n", "y=2\n"),
            (std::vector<std::string>{"x: 1 here, absent there", "y: absent here, 2 there"}));
}

// A JSON identity (a feature cache's) flattened to canonical lines, nested keys dotted, so its
// differences name the field: a changed stride, a recording added, a changed recording's content.
TEST(JsonIdentity, FlattensNestedFieldsAndNamesTheOnesThatDiffer) {
  const auto here =
      nlohmann::json::parse(R"({"stride": 2, "image": 128, "recordings_content": {"a.h5": "1f", "b.h5": "2e"},
                                              "seeds": [1, 2], "plain_hands": false})");
  EXPECT_EQ(CanonicalOfJson(here),
            "image=128\nplain_hands=false\nrecordings_content.a.h5=1f\nrecordings_content.b.h5=2e\nseeds=[1,2]\n"
            "stride=2\n");
  auto there = here;
  there["stride"] = 3;
  there["recordings_content"]["b.h5"] = "99";
  there["recordings_content"]["c.h5"] = "3d";
  EXPECT_TRUE(JsonIdentityDifferences(here, here).empty());
  EXPECT_EQ(JsonIdentityDifferences(here, there),
            (std::vector<std::string>{"recordings_content.b.h5: 2e here, 99 there", "stride: 2 here, 3 there",
                                      "recordings_content.c.h5: absent here, 3d there"}));
}

TEST(ConfigSchema, InferenceKeysSplitTheCanonicalText) {
  Options o;
  ConfigSchema s = Schema(o);
  s.MarkInference({"backbone", "seed"});
  EXPECT_TRUE(s.IsInference("seed"));
  EXPECT_FALSE(s.IsInference("lr"));
  EXPECT_FALSE(s.IsInference("no_such_key"));
  EXPECT_EQ(s.Canonical(ConfigSchema::Part::kTraining), "affordance.contact=true\nlr=0.001\nsteps=100\n");
  EXPECT_EQ(s.Canonical(ConfigSchema::Part::kInference), "backbone=embedded\nseed=0\n");
  EXPECT_EQ(s.Canonical(), "affordance.contact=true\nbackbone=embedded\nlr=0.001\nseed=0\nsteps=100\n");
  EXPECT_EQ(ErrorOf([&] { s.MarkInference({"sampler"}); }), "act: cannot mark unregistered key 'sampler' inference-time");
}

// A key added after runs were stored leaves their identity as it was until a run sets it.
TEST(ConfigSchema, KeysOmittedAtTheirDefaultLeaveTheCanonicalTextAsBefore) {
  Options o;
  ConfigSchema s = Schema(o);
  const std::string before = s.Canonical(ConfigSchema::Part::kTraining);
  int64_t shift = 0;
  s.Add("shift", &shift, "a key added later");
  s.MarkOmittedAtDefault({"shift"});
  EXPECT_EQ(s.Canonical(ConfigSchema::Part::kTraining), before);
  EXPECT_EQ(s.Canonical(), "affordance.contact=true\nbackbone=embedded\nlr=0.001\nseed=0\nsteps=100\n");
  s.Set("shift", "2");
  EXPECT_EQ(s.Canonical(), "affordance.contact=true\nbackbone=embedded\nlr=0.001\nseed=0\nshift=2\nsteps=100\n");
  ConfigSchema back = Schema(o);  // a run's canonical text sets the key back
  int64_t read = 0;
  back.Add("shift", &read, "");
  back.SetCanonical(s.Canonical(), "run");
  EXPECT_EQ(read, 2);
  EXPECT_EQ(ErrorOf([&] { s.MarkOmittedAtDefault({"nope"}); }),
            "act: cannot mark unregistered key 'nope' omitted at its default");
}

// A lower bound refuses a value below it, naming the key, and leaves the field as it was; the
// bound itself is not part of the canonical text.
TEST(ConfigSchema, ABoundedKeyRefusesValuesBelowItsBound) {
  Options o;
  ConfigSchema s = Schema(o);
  const std::string before = s.Canonical();
  s.MarkAtLeast({"lr", "steps"}, 0);
  EXPECT_EQ(s.Canonical(), before);
  EXPECT_EQ(ErrorOf([&] { s.Set("lr", "-1", "--set"); }), "--set: act key 'lr' must be at least 0, got -1");
  EXPECT_DOUBLE_EQ(o.lr, 1e-3) << "a refused value leaves the field as it was";
  EXPECT_EQ(ErrorOf([&] { s.Set("steps", "-3"); }), "act key 'steps' must be at least 0, got -3");
  s.Set("lr", "0");
  EXPECT_DOUBLE_EQ(o.lr, 0.0);
  EXPECT_EQ(ErrorOf([&] { s.MarkAtLeast({"backbone"}, 0); }), "act: cannot bound key 'backbone' of type text");
}

// A behaviour changed behind a version key: stored runs (whose text does not name it) keep
// meaning the old value, every new run names the new one.
TEST(ConfigSchema, AKeyOmittedAtALegacyValueReadsBackAsItWhenAbsent) {
  Options o;
  ConfigSchema s = Schema(o);
  const std::string before = s.Canonical();
  int64_t version = 2;
  s.Add("version", &version, "a behaviour's version");
  s.MarkOmittedAt("version", "1");
  EXPECT_EQ(version, 2) << "marking leaves the value as it was";
  EXPECT_NE(s.Canonical().find("version=2\n"), std::string::npos) << s.Canonical();
  s.Set("version", "1");
  EXPECT_EQ(s.Canonical(), before);
  ConfigSchema back = Schema(o);
  int64_t read = 2;
  back.Add("version", &read, "");
  back.MarkOmittedAt("version", "1");
  back.SetCanonical(before, "stored run");
  EXPECT_EQ(read, 1);
  EXPECT_EQ(ErrorOf([&] { s.MarkOmittedAt("version", "one"); }).find("act: key 'version' cannot hold the legacy value"),
            0u);
  EXPECT_EQ(ErrorOf([&] { s.MarkOmittedAt("nope", "1"); }),
            "act: cannot mark unregistered key 'nope' omitted at a legacy value");
}

TEST(ConfigSchema, CanonicalDoublesReadBackExactly) {
  for (double v : {0.1, 1.0 / 3.0, 1e-300, 123456789.125, -2.5e-7, 0.0})
    EXPECT_EQ(std::strtod(CanonicalDouble(v).c_str(), nullptr), v) << CanonicalDouble(v);
  EXPECT_EQ(CanonicalDouble(0.1), "0.1");
}

}  // namespace
}  // namespace g2p
