// The rollout loop and what a demo records.
#include "sim_bullet/tasks/rollout.h"

#include <algorithm>

#include <Eigen/Dense>

#include "core/util/check.h"

namespace g2p::tasks {
namespace {

void Append(Demo& d, const Observation& o, const robot::Action& a, const std::vector<double>& state,
            const std::vector<float>& centroids) {
  // As the controller applies it: a learned policy's action may leave [−1, 1], the arm clamps it.
  for (const double x : a) d.actions.push_back(std::clamp(x, -1.0, 1.0));
  d.states.insert(d.states.end(), state.begin(), state.end());
  d.state_dim = static_cast<int64_t>(state.size());
  d.ee_pos.insert(d.ee_pos.end(), o.ee_pos.begin(), o.ee_pos.end());
  d.ee_ori.insert(d.ee_ori.end(), o.ee_ori.begin(), o.ee_ori.end());
  d.gripper_states.insert(d.gripper_states.end(), o.gripper_states.begin(), o.gripper_states.end());
  d.joint_states.insert(d.joint_states.end(), o.joint_states.data(), o.joint_states.data() + robot::kArmJoints);
  d.agentview_rgb.insert(d.agentview_rgb.end(), o.agentview_rgb.begin(), o.agentview_rgb.end());
  d.eye_in_hand_rgb.insert(d.eye_in_hand_rgb.end(), o.eye_in_hand_rgb.begin(), o.eye_in_hand_rgb.end());
  d.object_centroids.insert(d.object_centroids.end(), centroids.begin(), centroids.end());
  d.centroid_objects = static_cast<int64_t>(centroids.size() / 3);
}

// The grasp that just happened: where the pads closed, seen from the policy camera.
DemoGrasp GraspTruth(const TaskInstance& env, uint32_t step) {
  DemoGrasp g;
  g.frame = step;
  const Eigen::Vector3d c = env.arm().PadCentre();
  g.contact = {c.x(), c.y(), c.z()};
  g.valid = ProjectToImage(env.spec().PolicyCamera(env), c, &g.uv);
  const Eigen::Isometry3f pose = env.world().Pose(env.arm().grasped());
  const Eigen::Quaternionf q(pose.linear());
  g.object_pose = {pose.translation().x(), pose.translation().y(), pose.translation().z(), q.w(), q.x(), q.y(), q.z()};
  return g;
}

}  // namespace

const char* OutcomeName(Outcome o) {
  switch (o) {
    case Outcome::kSuccess:
      return "success";
    case Outcome::kHeldTarget:
      return "held_target";
    case Outcome::kHeldOther:
      return "held_other";
    case Outcome::kNoGrasp:
      return "no_grasp";
  }
  return "?";
}

Outcome RolloutResult::outcome() const {
  if (success) return Outcome::kSuccess;
  if (held_target) return Outcome::kHeldTarget;
  return held_other ? Outcome::kHeldOther : Outcome::kNoGrasp;
}

bool ProjectToImage(const render::Camera& camera, const Eigen::Vector3d& p, std::array<float, 2>* uv) {
  const Eigen::Vector3f c = camera.T_wc * p.cast<float>();
  if (c.z() <= 0) return false;
  (*uv)[0] = camera.K(0, 0) * c.x() / c.z() + camera.K(0, 2);
  (*uv)[1] = camera.K(1, 1) * c.y() / c.z() + camera.K(1, 2);
  return (*uv)[0] >= 0 && (*uv)[0] < camera.width && (*uv)[1] >= 0 && (*uv)[1] < camera.height;
}

RolloutResult Rollout(TaskInstance& env, Policy& policy, const RolloutOptions& options, Demo* demo) {
  RolloutRun r(env, policy.needs_images(), policy.needs_privileged_state(), options, demo);
  while (!r.done()) r.Step(policy.Act(r.observation()));
  return r.result();
}

RolloutRun::RolloutRun(TaskInstance& env, bool images, bool privileged, const RolloutOptions& options, Demo* demo)
    : env_(env),
      images_(options.record || images),
      privileged_(privileged),
      options_(options),
      demo_(options.record ? demo : nullptr),
      horizon_(options.horizon > 0 ? options.horizon : env.spec().horizon()),
      target_(env.Find(env.spec().target_object())) {
  if (demo) *demo = Demo{};
  obs_ = env_.Observe(images_, privileged_);
  if (target_ >= 0) {
    std::copy(obs_.ee_ori.begin(), obs_.ee_ori.end(), start_.hand_ori_start.begin());
    start_.object_start = env_.ObjectPose(target_);
  }
  if (done()) Close();
}

void RolloutRun::Step(const robot::Action& a) {
  G2P_CHECK(!done(), "a rollout stepped past its end");
  const int held_before = env_.arm().grasped();
  const std::vector<double> state = demo_ ? env_.State() : std::vector<double>{};
  // Read before the step: they belong to the observation the action was chosen on.
  const std::vector<float> centroids = demo_ ? env_.ObjectCentroids() : std::vector<float>{};
  if (a[6] > 0 && !r_.first_close && target_ >= 0) {  // as FirstClose reads a recorded demo
    analysis::CloseEvent e = start_;
    e.step = t_;
    e.object_index = target_;
    std::copy(obs_.ee_pos.begin(), obs_.ee_pos.end(), e.hand.begin());
    std::copy(obs_.ee_ori.begin(), obs_.ee_ori.end(), e.hand_ori.begin());
    e.object = env_.ObjectPose(target_);
    r_.first_close = e;
  }
  const bool holds = env_.Step(a);
  if (after_ < 0) r_.steps = t_ + 1;  // every step until the first success, then the steps to it
  if (after_ >= 0 || holds) ++after_;
  r_.success = after_ >= 0 && holds;  // and still holding now
  if (const int held = env_.arm().grasped(); held >= 0) (held == target_ ? r_.held_target : r_.held_other) = true;
  if (held_before >= 0 && env_.arm().grasped() != held_before) ++r_.releases;
  if (demo_) {
    Append(*demo_, obs_, a, state, centroids);
    demo_->rewards.push_back(holds ? 1.0 : 0.0);
    demo_->dones.push_back(after_ == options_.after_success && holds ? 1 : 0);
    if (held_before < 0 && env_.arm().grasped() >= 0)
      demo_->grasps.push_back(GraspTruth(env_, static_cast<uint32_t>(t_)));
  }
  ++t_;
  // A video reuses the observation's policy-camera image instead of rendering it again.
  obs_ = env_.Observe(images_ || static_cast<bool>(options_.on_frame), privileged_);
  if (options_.on_frame) options_.on_frame(obs_.agentview_rgb, env_);
  if (done()) Close();
}

void RolloutRun::Close() {
  if (!demo_) return;
  demo_->steps = static_cast<int64_t>(demo_->rewards.size());
  demo_->image_size = kImageSize;
  demo_->camera = env_.spec().policy_camera();
  demo_->seed = env_.seed();
}

}  // namespace g2p::tasks
