// Loader metadata of demos files and the conventions of published ones (see demos_layout.h).
#include "core/data/io/demos_layout.h"

#include <algorithm>
#include <nlohmann/json.hpp>

#include "core/random/rng.h"
#include "core/util/check.h"

namespace g2p::demos_layout {
namespace {

// Rows 1…T−1 of a (T × width) stream, then its last row again.
template <typename T>
std::vector<T> Shifted(const std::vector<T>& v, int64_t steps) {
  if (steps == 0) return v;
  const size_t width = v.size() / static_cast<size_t>(steps);
  std::vector<T> out(v.begin() + static_cast<std::ptrdiff_t>(width), v.end());
  out.insert(out.end(), v.end() - static_cast<std::ptrdiff_t>(width), v.end());
  return out;
}

std::vector<double> EeStates(const Demo& d) {  // LIBERO's ee_states: position, then axis-angle
  std::vector<double> out;
  for (int64_t t = 0; t < d.steps; ++t) {
    out.insert(out.end(), d.ee_pos.begin() + 3 * t, d.ee_pos.begin() + 3 * t + 3);
    out.insert(out.end(), d.ee_ori.begin() + 3 * t, d.ee_ori.begin() + 3 * t + 3);
  }
  return out;
}

}  // namespace

void WriteNextObs(const h5::Location& loc, const std::string& base, const Demo& d) {
  const int64_t t = d.steps;
  const std::string next = base + "/next_obs/";
  if (d.image_size > 0) {
    const int64_t s = d.image_size;
    h5::Write(loc, next + "agentview_rgb", {t, s, s, 3}, Shifted(d.agentview_rgb, t).data(), true);
    h5::Write(loc, next + "eye_in_hand_rgb", {t, s, s, 3}, Shifted(d.eye_in_hand_rgb, t).data(), true);
  }
  h5::Write(loc, next + "ee_pos", {t, 3}, Shifted(d.ee_pos, t).data());
  h5::Write(loc, next + "ee_ori", {t, 3}, Shifted(d.ee_ori, t).data());
  h5::Write(loc, next + "ee_states", {t, 6}, Shifted(EeStates(d), t).data());
  h5::Write(loc, next + "gripper_states", {t, 2}, Shifted(d.gripper_states, t).data());
  h5::Write(loc, next + "joint_states", {t, d.joints}, Shifted(d.joint_states, t).data());
}

void WriteEeStates(const h5::Location& loc, const std::string& base, const Demo& d) {
  h5::Write(loc, base + "/obs/ee_states", {d.steps, 6}, EeStates(d).data());
}

void WriteFileMetadata(const h5::Location& loc, const std::string& env_args, int64_t demos, int64_t total,
                       const DemosOptions& options) {
  const auto args = nlohmann::json::parse(env_args, nullptr, false);
  const auto text = [&](const char* key) {
    return args.is_object() && args.contains(key) && args[key].is_string() ? args[key].get<std::string>() : "";
  };
  h5::WriteAttribute(loc, "/data", "g2p_format", std::string(kDemosFormat));
  // LIBERO's check_dataset_integrity.py reads a tag ("libero-v1" on its own datasets): ours names
  // our layout, so the script runs and does not take the file for one of LIBERO's.
  h5::WriteAttribute(loc, "/data", "tag", std::string(kDemosFormat));
  h5::WriteAttribute(loc, "/data", "macros_image_convention", std::string("opencv"));
  h5::WriteAttribute(loc, "/data", "num_demos", demos);
  h5::WriteAttribute(loc, "/data", "total", total);
  if (!text("task").empty()) {
    h5::WriteAttribute(loc, "/data", "env_name", text("task"));
    const nlohmann::json problem = {
        {"problem_name", text("task")}, {"domain_name", "g2p_kitchen"}, {"language_instruction", text("prompt")}};
    h5::WriteAttribute(loc, "/data", "problem_info", problem.dump());
  }
  // robomimic's split_train_val: a shuffled list of the demos, valid_fraction of it for validation.
  const uint64_t seed =
      args.is_object() && args.contains("seed") && args["seed"].is_number_unsigned() ? args["seed"].get<uint64_t>() : 0;
  std::vector<int64_t> order = Rng(seed, 0x6d61736b /* "mask" */).Permutation(demos);
  int64_t valid = static_cast<int64_t>(options.valid_fraction * static_cast<double>(demos));
  if (options.valid_fraction > 0 && demos >= 2) valid = std::clamp<int64_t>(valid, 1, demos - 1);
  std::vector<std::string> train_names, valid_names;
  for (int64_t i = 0; i < demos; ++i) (i < valid ? valid_names : train_names).push_back(Str("demo_", order[i]));
  std::sort(train_names.begin(), train_names.end());
  std::sort(valid_names.begin(), valid_names.end());
  if (h5::Exists(loc, "/mask")) h5::Delete(loc, "/mask");
  h5::CreateGroups(loc, "/mask");
  h5::WriteStrings(loc, "/mask/train", train_names);
  h5::WriteStrings(loc, "/mask/valid", valid_names);
}

std::string ImageConventionOf(const h5::Location& loc) {
  return h5::HasAttribute(loc, "/data", "macros_image_convention")
             ? h5::ReadStringAttribute(loc, "/data", "macros_image_convention")
             : "opencv";
}

void ToTopRowFirst(Demo& d) {
  const size_t row = static_cast<size_t>(d.image_size) * 3, frame = row * static_cast<size_t>(d.image_size);
  for (std::vector<uint8_t>* images : {&d.agentview_rgb, &d.eye_in_hand_rgb})
    for (size_t f = 0; f + frame <= images->size(); f += frame)
      for (int64_t r = 0; r < d.image_size / 2; ++r)
        std::swap_ranges(images->begin() + f + r * row, images->begin() + f + (r + 1) * row,
                         images->begin() + f + (d.image_size - 1 - r) * row);
}

}  // namespace g2p::demos_layout
