// A simulated person playing Project Kitchen bare-handed in VR: a body that walks between
// stations, a head camera that looks at what it is doing (with glances), and two 26-joint hands
// that reach along minimum-jerk paths through player-specific, multi-modal approach directions,
// close their fingers just before contact, carry, tilt, ladle and stir, idle and explore, and
// sometimes get it wrong and try again. Everything a player does is drawn from its seeded
// style, so sessions are reproducible and players differ.
#pragma once

#include <Eigen/Geometry>
#include <array>
#include <cstdint>
#include <deque>
#include <functional>
#include <string>

#include "core/random/rng.h"
#include "sim_bullet/kitchen/hand_model.h"
#include "sim_bullet/kitchen/recipes.h"

namespace g2p::kitchen {

struct PlayerStyle {
  Side dominant = Side::kRight;
  double speed = 1.0;                        // multiplies every motion's pace
  double grip_curl = 0.85;                   // curl amplitude when holding
  double eye_height = 1.65;                  // metres
  double mistake_rate = 0.08;                // per placement: put down in the wrong spot, then retry
  double explore_rate = 0.15;                // per subtask: touch or lift something else first
  double idle_rate = 0.2;                    // per subtask: pause and look around
  std::array<double, 5> approach_weights{};  // side-left, side-front, side-right, top, top-tilted
  static PlayerStyle Sample(Rng& rng);
};

// What the player's body, head and hands are doing in one frame.
struct PlayerState {
  Eigen::Vector2d body = Eigen::Vector2d::Zero();  // floor position
  double yaw = 0;
  double crouch = 0;                                // m the eyes are lowered by bending or crouching
  Eigen::Vector3d gaze = Eigen::Vector3d::UnitX();  // the point the head looks at
  std::array<HandPose, 2> hands;                    // 0 left, 1 right
  std::array<int, 2> holding = {-1, -1};            // object per hand
};

// A grasp/release as the game logs it (the recording's /events) and as it truly happened
// (/truth/contacts): frame-accurate, with the palm position at contact.
struct Interaction {
  uint32_t frame;
  int hand;
  int object;
  bool grasp;  // false: release
  Eigen::Vector3d palm;
};

class Player {
 public:
  Player(PlayerStyle style, uint64_t seed, const Layout& layout);
  ~Player();  // defined where Action is complete
  Player(const Player&) = delete;
  Player& operator=(const Player&) = delete;

  // Plans the subtask from the current scene; Busy() until its actions have run.
  void Begin(const Subtask& s, const KitchenWorld& w, const Liquids& l);
  bool Busy() const { return !actions_.empty(); }
  // Advances one 30 Hz frame: moves body, head and hands, holds and releases objects in w.
  void Tick(uint32_t frame, KitchenWorld& w, Liquids& l, std::vector<Interaction>& log);

  const PlayerState& state() const { return state_; }
  const PlayerStyle& style() const { return style_; }
  const HandModel& hand_model(int h) const { return models_[h]; }

 private:
  struct Action;
  void PlanPickPlace(const KitchenWorld& w, int object, const Eigen::Vector3d& goal, bool mistake);
  void PlanPour(const Subtask& s, const KitchenWorld& w, const Liquids& l, int source, int receiver);
  void PlanLadle(const Subtask& s, const KitchenWorld& w, const Liquids& l, int ladle, int source, int receiver);
  void PlanStir(const KitchenWorld& w, int tool, int target);
  void PlanExplore(const KitchenWorld& w);
  // Tick's parts: the palm (a point in the hand's frame) and the motions that move it.
  Eigen::Vector3d PalmOf(int hand) const;
  void SetPalm(int hand, const Eigen::Vector3d& palm, const Eigen::Quaterniond& q);
  void StartAction(Action& a);
  void StepWalk(const Action& a, double s);
  bool StepTilt(Action& a, KitchenWorld& w, Liquids& l, bool done);  // returns done
  bool StepAction(Action& a, double tau, uint32_t frame, KitchenWorld& w, Liquids& l, std::vector<Interaction>& log);
  void RestFreeHands(uint32_t frame, KitchenWorld& w);
  void WalkTo(const Eigen::Vector3d& work);
  Eigen::Vector2d StandWithinReach(const Eigen::Vector2d& stand, const Eigen::Vector3d& work) const;
  bool BodyClear(const Eigen::Vector2d& floor_point) const;  // no counter or wall where the body would be
  void Reach(int hand, const Eigen::Vector3d& palm, const Eigen::Quaterniond& orientation, double seconds, double curl);
  // Reaches and grasps; returns the hand orientation it grasped with, which plans must carry
  // with (a held object turns with the hand). fingers: their direction, or null for the default.
  Eigen::Quaterniond GraspAt(int hand, int object, const Eigen::Vector3d& grasp, const Eigen::Vector3d& approach,
                             const Eigen::Vector3d* fingers = nullptr);
  void ReleaseAt(int hand, const Eigen::Vector3d& palm, const Eigen::Quaterniond& q);
  Eigen::Vector3d ApproachDirection(const Eigen::Vector3d& object, bool top_ok);
  Eigen::Quaterniond PalmFacing(const Eigen::Vector3d& approach, const Eigen::Vector3d& fingers) const;
  Eigen::Vector3d RestPalm(int hand) const;
  int ChooseHand(const Eigen::Vector3d& object);  // the side's hand for things off to one side
  double Jitter(double lo, double hi) { return rng_.Uniform(lo, hi); }

  PlayerStyle style_;
  Rng rng_;
  const Layout& layout_;
  std::array<HandModel, 2> models_;
  PlayerState state_;
  std::deque<Action> actions_;
  std::array<Eigen::Isometry3d, 2> grip_{};  // object pose relative to the wrist while held
  int dominant_ = 1;
};

}  // namespace g2p::kitchen
