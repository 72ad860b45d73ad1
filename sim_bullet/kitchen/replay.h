// Re-rendering a recorded session: the kitchen's fixtures and the recorded objects (catalogue
// meshes at their recorded sizes) as renderer instances at any frame, with that frame's camera.
#pragma once

#include <vector>

#include "core/data/io/recording.h"
#include "sim_bullet/kitchen/layout.h"
#include "sim_bullet/render/renderer.h"

namespace g2p::kitchen {

class Replay {
 public:
  explicit Replay(const Recording& r);  // the recording must outlive the Replay
  int64_t frames() const { return r_.frames(); }
  int32_t objects() const { return static_cast<int32_t>(r_.objects()); }
  static constexpr int32_t kHandId = 3000;  // mask ids of the left (3000) and right (3001) hand
  // Fixtures, objects and (unless hands = false) the tracked hands' joints as the game draws them.
  std::vector<render::Instance> Scene(int64_t frame, bool hands = true) const;
  render::Camera Camera(int64_t frame, int width = 0, int height = 0) const;  // 0: the recorded size

 private:
  const Recording& r_;
  const Layout& layout_;
  std::vector<render::Mesh> fixtures_, objects_;
  std::vector<Eigen::Vector3f> colours_;  // per object, looked up once (Scene runs per frame)
  render::Mesh joint_, palm_;
};

}  // namespace g2p::kitchen
