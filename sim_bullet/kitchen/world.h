// A kitchen in Bullet: the layout's fixtures as static boxes, the objects as dynamic compound
// bodies that obey physics whenever no hand holds them. A held object is kinematic and follows
// the hand exactly; on release it becomes dynamic again with the hand's last velocity.
// Deterministic: the same layout, objects and calls give the same poses, bit for bit.
#pragma once

#include <Eigen/Geometry>
#include <memory>
#include <vector>

#include "sim_bullet/kitchen/layout.h"
#include "sim_bullet/kitchen/objects.h"
#include "sim_bullet/render/renderer.h"

namespace g2p::kitchen {

class KitchenWorld {
 public:
  // 120 Hz: stable for kitchen-sized objects with CCD and small margins (tests), and twice as
  // fast as 240 Hz, which play at 120× real time needs.
  static constexpr double kPhysicsHz = 120.0;

  KitchenWorld(const Layout& layout, std::vector<ObjectSpec> objects);
  ~KitchenWorld();
  KitchenWorld(const KitchenWorld&) = delete;
  KitchenWorld& operator=(const KitchenWorld&) = delete;

  static constexpr float kFallenBelowZ = -0.3f;  // m: an object this far under the floor has left the kitchen

  // Advances in fixed 1/120 s substeps; objects that fell out of the kitchen reappear where they started.
  void Step(double seconds);
  double time() const { return time_; }
  int respawns() const { return respawns_; }

  const Layout& layout() const { return layout_; }
  int objects() const { return static_cast<int>(specs_.size()); }
  const ObjectSpec& spec(int i) const { return specs_[i]; }
  const ObjectKind& kind(int i) const { return *kinds_[i]; }
  int Find(const std::string& kind, int nth = 0) const;  // index of the nth object of a kind, or −1

  Eigen::Isometry3f Pose(int i) const;  // object frame (bottom centre) → world
  Eigen::Vector3f Velocity(int i) const;
  void Hold(int i, const Eigen::Isometry3f& pose);  // kinematic at pose until Release
  void Release(int i);
  bool held(int i) const;

  // Kinematic boxes that push objects and are moved by their owner (a robot's hand and fingers);
  // moving one sets its velocity for the contact solver from the previous pose.
  int AddKinematicBox(const Eigen::Vector3f& half_extents);
  void MoveKinematic(int box, const Eigen::Isometry3f& pose);
  // Whether two bodies have a contact point (within `slop` metres) after the last step; for a
  // box, only contacts whose normal lies within acos(min_cos) of ±axis (a finger's pad, not its tip).
  bool BoxTouches(int box, int object, const Eigen::Vector3f& axis, float min_cos, float slop = 0.002f) const;
  bool ObjectsTouch(int a, int b, float slop = 0.002f) const;
  bool TouchesFixture(int object, const std::string& fixture, float slop = 0.002f) const;

  // Fixtures then objects, ids: fixtures 1000+k, objects their index, for the renderer.
  std::vector<render::Instance> Scene() const;

 private:
  struct Bullet;
  const Layout& layout_;
  std::vector<ObjectSpec> specs_;
  std::vector<const ObjectKind*> kinds_;
  std::vector<render::Mesh> meshes_;  // scaled visual meshes, one per object
  std::vector<render::Mesh> fixture_meshes_;
  void RespawnFallen();
  // a, b: btCollisionObject*; axis: null for any contact normal.
  bool Touch(const void* a, const void* b, float slop, const Eigen::Vector3f* axis = nullptr, float min_cos = 0) const;
  std::unique_ptr<Bullet> bullet_;
  double time_ = 0.0;
  int respawns_ = 0;
};

}  // namespace g2p::kitchen
