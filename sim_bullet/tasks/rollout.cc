// The rollout loop and what a demo records.
#include "sim_bullet/tasks/rollout.h"

#include <Eigen/Dense>

namespace g2p::tasks {
namespace {

void Append(Demo& d, const Observation& o, const robot::Action& a, const std::vector<double>& state,
            const std::vector<float>& centroids) {
  d.actions.insert(d.actions.end(), a.begin(), a.end());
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

bool ProjectToImage(const render::Camera& camera, const Eigen::Vector3d& p, std::array<float, 2>* uv) {
  const Eigen::Vector3f c = camera.T_wc * p.cast<float>();
  if (c.z() <= 0) return false;
  (*uv)[0] = camera.K(0, 0) * c.x() / c.z() + camera.K(0, 2);
  (*uv)[1] = camera.K(1, 1) * c.y() / c.z() + camera.K(1, 2);
  return (*uv)[0] >= 0 && (*uv)[0] < camera.width && (*uv)[1] >= 0 && (*uv)[1] < camera.height;
}

RolloutResult Rollout(TaskInstance& env, Policy& policy, const RolloutOptions& options, Demo* demo) {
  RolloutResult r;
  const int horizon = options.horizon > 0 ? options.horizon : env.spec().horizon();
  const bool images = options.record || policy.needs_images();
  if (demo) *demo = Demo{};
  const bool privileged = policy.needs_privileged_state();
  Observation obs = env.Observe(images, privileged);
  int after = -1;  // steps taken since the first success
  for (int t = 0; t < horizon && after < options.after_success; ++t) {
    const int held_before = env.arm().grasped();
    const robot::Action a = policy.Act(obs);
    const std::vector<double> state = options.record ? env.State() : std::vector<double>{};
    // Read before the step: they belong to the observation the action was chosen on.
    const std::vector<float> centroids = options.record ? env.ObjectCentroids() : std::vector<float>{};
    const bool holds = env.Step(a);
    if (after < 0) r.steps = t + 1;  // every step until the first success, then the steps to it
    if (after >= 0 || holds) ++after;
    r.success = after >= 0 && holds;  // and still holding now
    if (options.record && demo) {
      Append(*demo, obs, a, state, centroids);
      demo->rewards.push_back(holds ? 1.0 : 0.0);
      demo->dones.push_back(after == options.after_success && holds ? 1 : 0);
      if (held_before < 0 && env.arm().grasped() >= 0)
        demo->grasps.push_back(GraspTruth(env, static_cast<uint32_t>(t)));
    }
    // A video reuses the observation's policy-camera image instead of rendering it again.
    obs = env.Observe(images || static_cast<bool>(options.on_frame), privileged);
    if (options.on_frame) options.on_frame(obs.agentview_rgb, env);
  }
  if (options.record && demo) {
    demo->steps = static_cast<int64_t>(demo->rewards.size());
    demo->image_size = kImageSize;
    demo->camera = env.spec().policy_camera();
    demo->seed = env.seed();
  }
  return r;
}

}  // namespace g2p::tasks
