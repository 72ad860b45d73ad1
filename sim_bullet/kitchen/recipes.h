// Recipes: ordered subtasks over the three primitives (pick-and-place, pour, tool use), each
// with a success predicate evaluated from scene state (Sec. III-B): spatial (an object on or in
// a region or container), count (n items in a container), volume (transferred volume ≥ target,
// V = ℓ·C). Every subtask has an English and a Chinese prompt.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "sim_bullet/kitchen/liquid.h"

namespace g2p::kitchen {

enum class Primitive : uint8_t { kPickPlace = 0, kPour = 1, kToolUse = 2 };
enum class PredicateKind : uint8_t { kSpatial = 0, kCount = 1, kVolume = 2 };  // recorded as in /progress/done

struct Subtask {
  Primitive primitive = Primitive::kPickPlace;
  std::string object;  // the kind handled: item placed, vessel poured from, tool used
  std::string source;  // tool use: the container scooped from
  std::string target;  // a region name, or a container kind
  PredicateKind predicate = PredicateKind::kSpatial;
  int count = 1;         // count: items of `object` ("ingredient" = any ingredient) in target
  double volume_ml = 0;  // volume: transferred into target during this subtask
  std::string prompt_en, prompt_zh;
};

struct InitialObject {
  std::string kind;
  std::string region;  // where it starts
  double fill = 0.0;   // initial ℓ for containers
};

struct Recipe {
  std::string name, name_zh, cuisine;
  std::vector<InitialObject> objects;
  std::vector<Subtask> subtasks;
};

const std::vector<Recipe>& Recipes();  // ≥ 8
const Recipe& FindRecipe(const std::string& name);

// The scene state a predicate needs at one instant; `inflow_at_start` is the target's
// cumulative inflow when the subtask began (volume predicates count from there).
struct PredicateContext {
  const KitchenWorld& world;
  const Liquids& liquids;
  double inflow_at_start = 0.0;
};
bool Satisfied(const Subtask& s, const PredicateContext& c);

// Whether object i sits in container j (inside its opening, above its floor, below its rim).
bool InContainer(const KitchenWorld& w, int i, int j);
// The index of the object a subtask names (the first of its kind), or −1.
int ObjectOf(const KitchenWorld& w, const std::string& kind);

}  // namespace g2p::kitchen
