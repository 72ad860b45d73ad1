// Re-rendering recorded sessions.
#include "sim_bullet/kitchen/replay.h"

#include "sim_bullet/kitchen/objects.h"

namespace g2p::kitchen {

Replay::Replay(const Recording& r) : r_(r), layout_(FindLayout(r.scene)) {
  for (const auto& f : layout_.fixtures) fixtures_.push_back(render::Box(f.half_extents));
  for (int i = 0; i < r.objects(); ++i) {
    const ObjectKind& kind = FindKind(r.object_names[i]);
    colours_.push_back(kind.colour);
    render::Mesh m = kind.mesh;
    const float s = r.object_scale.empty() ? 1.0f : r.object_scale[i];
    for (auto& v : m.vertices) v *= s;
    objects_.push_back(std::move(m));
  }
  joint_ = render::Sphere(0.009f, 4, 6);
  palm_ = render::Sphere(0.028f, 6, 8);
}

std::vector<render::Instance> Replay::Scene(int64_t t, bool hands) const {
  std::vector<render::Instance> scene;
  for (size_t k = 0; k < fixtures_.size(); ++k)
    scene.push_back({&fixtures_[k], Eigen::Isometry3f(Eigen::Translation3f(layout_.fixtures[k].centre)),
                     layout_.fixtures[k].colour, 1000 + static_cast<int32_t>(k)});
  for (int i = 0; i < r_.objects(); ++i) {
    const float* p = &r_.object_poses[(t * r_.objects() + i) * 7];
    const Eigen::Isometry3f pose = Eigen::Translation3f(p[0], p[1], p[2]) * Eigen::Quaternionf(p[3], p[4], p[5], p[6]);
    scene.push_back({&objects_[i], pose, colours_[i], i});
  }
  // The hands as the game draws them: where the headset reports them, hidden while untracked.
  if (hands)
    for (int h = 0; h < 2; ++h) {
      const HandStream& hs = r_.hand(h);
      if (!hs.tracked[t]) continue;
      for (int j = 0; j < kHandJoints; ++j) {
        const float* p = &hs.joints[(t * kHandJoints + j) * 7];
        scene.push_back({j == 0 ? &palm_ : &joint_, Eigen::Isometry3f(Eigen::Translation3f(p[0], p[1], p[2])),
                         Eigen::Vector3f(0.86f, 0.66f, 0.52f), kHandId + h});
      }
    }
  return scene;
}

render::Camera Replay::Camera(int64_t t, int width, int height) const {
  render::Camera cam;
  cam.width = width > 0 ? width : static_cast<int>(r_.width);
  cam.height = height > 0 ? height : static_cast<int>(r_.height);
  const float sx = static_cast<float>(cam.width) / r_.width, sy = static_cast<float>(cam.height) / r_.height;
  for (int i = 0; i < 9; ++i) cam.K(i / 3, i % 3) = static_cast<float>(r_.K[i]);
  cam.K.row(0) *= sx;  // a resized image: intrinsics scale with it
  cam.K.row(1) *= sy;
  Eigen::Matrix4f T;
  for (int i = 0; i < 16; ++i) T(i / 4, i % 4) = static_cast<float>(r_.T_wc[t * 16 + i]);
  cam.T_wc = Eigen::Isometry3f(T);
  return cam;
}

}  // namespace g2p::kitchen
