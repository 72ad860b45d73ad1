#include "learners/policy/demo_rows.h"

#include <algorithm>

#include "core/util/hash.h"

namespace g2p::learners {

DemoRows MakeDemoRows(const TrainSet& data, const ObservationEncoder& encoder, bool full_features,
                      const PoseReference* pose, bool privileged_state) {
  DemoRows t;
  t.encoded = EncodeDemos(data, encoder, full_features, privileged_state);
  const std::optional<PoseTargets> targets = pose ? std::optional<PoseTargets>(pose->targets()) : std::nullopt;
  for (size_t r = 0; r < t.encoded.index.size(); ++r) {
    const auto [d, s] = t.encoded.index[r];
    const Demo& demo = data.demos[d];
    Action x;
    std::copy_n(&demo.actions[s * kActionDim], kActionDim, x.begin());
    if (targets)  // where the recorded Δ sent the hand from where it was
      x = targets->ToTarget(x, {demo.ee_pos[s * 3], demo.ee_pos[s * 3 + 1], demo.ee_pos[s * 3 + 2]},
                            {demo.ee_ori[s * 3], demo.ee_ori[s * 3 + 1], demo.ee_ori[s * 3 + 2]});
    t.actions.push_back(x);
    t.demo_first.push_back(t.encoded.first_row[d]);
    t.demo_last.push_back(t.encoded.first_row[d] + demo.steps - 1);
  }
  return t;
}

std::vector<double> DemoRows::ProprioMatrix() const {
  std::vector<double> m;
  for (const auto& row : encoded.proprio) m.insert(m.end(), row.begin(), row.end());
  return m;
}

std::vector<double> DemoRows::ActionMatrix() const {
  std::vector<double> m;
  for (const Action& a : actions) m.insert(m.end(), a.begin(), a.end());
  return m;
}

std::vector<double> DemoRows::StateMatrix() const {
  std::vector<double> m;
  for (const auto& row : encoded.privileged_state) m.insert(m.end(), row.begin(), row.end());
  return m;
}

std::string DemosContentHash(const TrainSet& data) {
  uint64_t h = kFnvOffset;
  for (const Demo& d : data.demos) {
    h = HashBytes(d.actions.data(), d.actions.size() * sizeof(double), h);
    h = HashBytes(d.ee_pos.data(), d.ee_pos.size() * sizeof(double), h);
    h = HashBytes(d.joint_states.data(), d.joint_states.size() * sizeof(double), h);
    h = HashBytes(d.agentview_rgb.data(), d.agentview_rgb.size(), h);
    h = HashBytes(d.eye_in_hand_rgb.data(), d.eye_in_hand_rgb.size(), h);
  }
  h = Fnv1a64(data.instruction, h);
  for (const std::string& s : data.instructions) h = Fnv1a64(s, h);
  return Hex64(h);
}

}  // namespace g2p::learners
