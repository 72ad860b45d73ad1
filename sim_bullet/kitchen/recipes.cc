// The recipe book, prompts in two languages, and predicate evaluation.
#include "sim_bullet/kitchen/recipes.h"

#include <map>

#include "core/util/check.h"
#include "core/util/find_named.h"

namespace g2p::kitchen {
namespace {

// Region names for the prompts.
const std::map<std::string, std::pair<std::string, std::string>> kRegionWords = {
    {"counter", {"the counter", "台面上"}},
    {"stove", {"the stove", "灶台上"}},
    {"sink", {"the sink", "水槽里"}},
    {"shelf", {"the shelf", "架子上"}},
    {"cabinet_top", {"the top of the cabinet", "柜子顶上"}},
    {"board_area", {"the cutting area", "砧板区"}}};

bool IsRegion(const std::string& t) {
  return kRegionWords.count(t) > 0;
}

std::string En(const std::string& kind) {
  std::string s = kind;
  for (char& c : s)
    if (c == '_') c = ' ';
  return s;
}
std::string Zh(const std::string& kind) {
  return kind == "ingredient" ? "食材" : FindKind(kind).name_zh;
}

Subtask Place(const std::string& object, const std::string& target) {
  Subtask s;
  s.object = object;
  s.target = target;
  if (IsRegion(target)) {
    s.prompt_en = "Put the " + En(object) + " on " + kRegionWords.at(target).first + ".";
    s.prompt_zh = "把" + Zh(object) + "放到" + kRegionWords.at(target).second + "。";
  } else {
    const bool flat = target == "plate" || target == "cutting_board";
    s.prompt_en = "Put the " + En(object) + (flat ? " on the " : " in the ") + En(target) + ".";
    s.prompt_zh = "把" + Zh(object) + (flat ? "放到" + Zh(target) + "上。" : "放进" + Zh(target) + "里。");
  }
  return s;
}

Subtask Gather(const std::string& what, int count, const std::string& container) {
  Subtask s = Place(what, container);
  s.predicate = PredicateKind::kCount;
  s.count = count;
  s.prompt_en = "Put " + std::to_string(count) + " " + En(what) + "s in the " + En(container) + ".";
  s.prompt_zh = "把" + std::to_string(count) + "样" + Zh(what) + "放进" + Zh(container) + "里。";
  return s;
}

Subtask Pour(const std::string& from, const std::string& into, double ml) {
  Subtask s;
  s.primitive = Primitive::kPour;
  s.object = from;
  s.target = into;
  s.predicate = PredicateKind::kVolume;
  s.volume_ml = ml;
  const std::string n = std::to_string(static_cast<int>(ml));
  s.prompt_en = "Pour " + n + " ml from the " + En(from) + " into the " + En(into) + ".";
  s.prompt_zh = "从" + Zh(from) + "倒" + n + "毫升到" + Zh(into) + "里。";
  return s;
}

Subtask Ladle(const std::string& from, const std::string& into, double ml) {
  Subtask s = Pour("ladle", into, ml);
  s.primitive = Primitive::kToolUse;
  s.source = from;
  const std::string n = std::to_string(static_cast<int>(ml));
  s.prompt_en = "Use the ladle to serve " + n + " ml from the " + En(from) + " into the " + En(into) + ".";
  s.prompt_zh = "用汤勺从" + Zh(from) + "舀" + n + "毫升到" + Zh(into) + "里。";
  return s;
}

Subtask Tool(const std::string& tool, const std::string& target) {
  Subtask s = Place(tool, target);
  s.primitive = Primitive::kToolUse;
  s.prompt_en = "Use the " + En(tool) + " in the " + En(target) + ".";
  s.prompt_zh = "用" + Zh(tool) + "在" + Zh(target) + "里翻炒。";
  return s;
}

std::vector<Recipe> Book() {
  return {
      {"tomato_soup",
       "番茄汤",
       "italian",
       {{"pot", "counter"},
        {"tomato", "counter"},
        {"jug", "sink", 0.9},
        {"ladle", "counter"},
        {"bowl", "counter"},
        {"plate", "counter"}},
       {Place("pot", "stove"), Place("tomato", "pot"), Pour("jug", "pot", 400), Ladle("pot", "bowl", 100),
        Place("bowl", "plate")}},
      {"garden_salad",
       "田园沙拉",
       "mediterranean",
       {{"bowl", "counter"},
        {"tomato", "counter"},
        {"carrot", "board_area"},
        {"onion", "counter"},
        {"plate", "counter"}},
       {Place("carrot", "bowl"), Gather("ingredient", 3, "bowl"), Place("bowl", "plate")}},
      {"wine_service",
       "酒水服务",
       "french",
       {{"wine_bottle", "counter", 0.8}, {"cup", "shelf"}, {"plate", "counter"}},
       {Place("cup", "counter"), Pour("wine_bottle", "cup", 120), Place("wine_bottle", "cabinet_top")}},
      {"bagel_breakfast",
       "百吉饼早餐",
       "american",
       {{"cream_cheese", "counter"},
        {"bowl", "counter"},
        {"plate", "counter"},
        {"jug", "counter", 0.6},
        {"cup", "counter"}},
       {Place("cream_cheese", "bowl"), Place("bowl", "plate"), Pour("jug", "cup", 150)}},
      {"stir_fry",
       "清炒时蔬",
       "chinese",
       {{"pan", "counter"},
        {"carrot", "board_area"},
        {"onion", "counter"},
        {"spatula", "counter"},
        {"knife", "board_area"}},
       {Place("pan", "stove"), Place("carrot", "pan"), Place("onion", "pan"), Tool("spatula", "pan")}},
      {"noodle_soup",
       "汤面",
       "chinese",
       {{"pot", "counter"}, {"jug", "sink", 1.0}, {"ladle", "counter"}, {"bowl", "shelf"}},
       {Place("pot", "stove"), Pour("jug", "pot", 500), Place("bowl", "counter"), Ladle("pot", "bowl", 120)}},
      {"green_tea",
       "绿茶",
       "japanese",
       {{"jug", "counter", 0.7}, {"cup", "shelf"}, {"plate", "counter"}},
       {Place("cup", "plate"), Pour("jug", "cup", 180), Place("jug", "sink")}},
      {"salsa",
       "莎莎酱",
       "mexican",
       {{"tomato", "counter"},
        {"onion", "counter"},
        {"cutting_board", "board_area"},
        {"knife", "counter"},
        {"bowl", "counter"}},
       {Place("tomato", "cutting_board"), Tool("knife", "cutting_board"), Place("tomato", "bowl"),
        Place("onion", "bowl")}},
      {"kitchen_cleanup",
       "收拾厨房",
       "any",
       {{"bowl", "counter"}, {"cup", "counter"}, {"pot", "stove"}, {"plate", "counter"}},
       {Place("bowl", "sink"), Place("cup", "sink"), Place("plate", "shelf"), Place("pot", "counter")}},
  };
}

}  // namespace

const std::vector<Recipe>& Recipes() {
  static const std::vector<Recipe> book = Book();
  return book;
}

const Recipe& FindRecipe(const std::string& name) {
  return FindNamed(Recipes(), name, "recipe");
}

int ObjectOf(const KitchenWorld& w, const std::string& kind) {
  return w.Find(kind);
}

bool InContainer(const KitchenWorld& w, int i, int j) {
  if (i == j || i < 0 || j < 0) return false;
  const Eigen::Isometry3f c = w.Pose(j);
  const Eigen::Vector3f p = c.inverse() * w.Pose(i).translation();  // in the container's frame
  const ObjectKind& k = w.kind(j);
  const float s = w.spec(j).scale;
  const float radius = (k.rim_radius > 0 ? k.rim_radius : 0.1f) * s;
  return p.head<2>().norm() < radius && p.z() > -0.01f && p.z() < k.height * s + 0.03f;
}

bool Satisfied(const Subtask& s, const PredicateContext& c) {
  const KitchenWorld& w = c.world;
  switch (s.predicate) {
    case PredicateKind::kSpatial: {
      const int i = ObjectOf(w, s.object);
      if (i < 0 || w.held(i) || w.Velocity(i).norm() > 0.2f) return false;  // placed, not in flight
      if (IsRegion(s.target)) {
        const Eigen::Vector3f p = w.Pose(i).translation() + Eigen::Vector3f(0, 0, 0.01f);
        if (!w.layout().region(s.target).Contains(p)) return false;
        // The stove, sink and cutting area are part of the counter top: "on the counter" means off them.
        if (s.target == "counter")
          for (const char* a : {"stove", "sink", "board_area"})
            if (w.layout().region(a).Contains(p)) return false;
        return true;
      }
      return InContainer(w, i, ObjectOf(w, s.target));
    }
    case PredicateKind::kCount: {
      const int j = ObjectOf(w, s.target);
      int n = 0;
      for (int i = 0; i < w.objects(); ++i) {
        const bool match =
            s.object == "ingredient" ? w.kind(i).category == Category::kIngredient : w.spec(i).kind == s.object;
        n += match && !w.held(i) && InContainer(w, i, j);
      }
      return n >= s.count;
    }
    case PredicateKind::kVolume: {
      const int j = ObjectOf(w, s.target);
      return j >= 0 && c.liquids.inflow_ml(j) - c.inflow_at_start >= s.volume_ml;
    }
  }
  return false;
}

}  // namespace g2p::kitchen
