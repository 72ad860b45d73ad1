// One rollout's world: the scene, the arm, the cameras, the step.
#include "sim_bullet/tasks/task.h"

#include <Eigen/Dense>
#include <algorithm>
#include <map>
#include <mutex>

#include "core/util/check.h"
#include "core/util/registry.h"
#include "sim_bullet/tasks/demonstrator.h"

namespace g2p::tasks {

TaskInstance::TaskInstance(const TaskSpec& spec, uint64_t seed) : spec_(spec), seed_(seed) {
  Rng rng(seed, 0x7a5c);
  scene_ = spec_.Sample(rng);
  layout_ = spec_.layout();
  for (const auto& [name, shift] : scene_.fixture_shifts) {
    const auto f = std::find_if(layout_.fixtures.begin(), layout_.fixtures.end(),
                                [&name = name](const kitchen::Fixture& x) { return x.name == name; });
    G2P_CHECK(f != layout_.fixtures.end(), spec_.name(), name);
    f->centre += shift;
  }
  world_ = std::make_unique<kitchen::KitchenWorld>(layout_, scene_.objects);
  arm_ = std::make_unique<robot::PandaArm>(*world_, scene_.robot_base, scene_.robot_start.value_or(robot::PandaHome()));
  liquids_ = std::make_unique<kitchen::Liquids>(*world_);
  for (const auto& [object, ml] : scene_.fills) liquids_->Set(object, ml);
  world_->Step(0.3);  // the scene settles before the first observation, as LIBERO's reset does
  success_ = spec_.Success(*this);
}

bool TaskInstance::Step(const robot::Action& action) {
  arm_->Command(action);
  const int substeps = static_cast<int>(kitchen::KitchenWorld::kPhysicsHz / robot::kControlHz);
  for (int k = 0; k < substeps; ++k) {
    arm_->Step(1.0 / kitchen::KitchenWorld::kPhysicsHz);
    world_->Step(1.0 / kitchen::KitchenWorld::kPhysicsHz);
    liquids_->Step(*world_, 1.0 / kitchen::KitchenWorld::kPhysicsHz);
  }
  ++steps_;
  return success_ = spec_.Success(*this);
}

render::Camera TaskInstance::HandCamera() const {
  // On the wrist, 12 cm behind the pads and 5 cm off the fingers' plane, looking along them.
  const Eigen::Isometry3d tcp = arm_->Tcp();
  Eigen::Isometry3d cam =
      tcp * Eigen::Translation3d(0.05, 0, -0.12) * Eigen::AngleAxisd(-0.35, Eigen::Vector3d::UnitY());
  return render::MakeCamera(kImageSize, kImageSize, 75.0f, cam.inverse().cast<float>());
}

std::vector<render::Instance> TaskInstance::Instances() const {
  std::vector<render::Instance> scene = world_->Scene();
  const auto robot = arm_->Instances();
  scene.insert(scene.end(), robot.begin(), robot.end());
  return scene;
}

void TaskInstance::Render(const render::Camera& camera, render::Frame& frame) {
  raster_.Render(Instances(), camera, render::Lighting{}, frame, Eigen::Vector3f(0.62f, 0.66f, 0.72f));
}

Observation TaskInstance::Observe(bool images, bool privileged_state) {
  Observation o;
  const Eigen::Isometry3d tcp = arm_->Tcp();
  const Eigen::AngleAxisd aa(tcp.linear());
  for (int k = 0; k < 3; ++k) {
    o.ee_pos[k] = tcp.translation()[k];
    o.ee_ori[k] = aa.angle() * aa.axis()[k];
  }
  o.gripper_states = {arm_->width() / 2, -arm_->width() / 2};
  o.joint_states = arm_->q();
  if (images) {
    Render(spec_.PolicyCamera(*this), policy_frame_);
    o.agentview_rgb = policy_frame_.rgb;
    render::Frame f;
    Render(HandCamera(), f);
    o.eye_in_hand_rgb = f.rgb;
  }
  if (privileged_state) o.privileged_state = State();
  return o;
}

std::vector<float> TaskInstance::ObjectCentroids() const {
  if (policy_frame_.mask.empty()) return {};
  return render::MaskCentroids(policy_frame_, world_->objects());  // the world's objects are ids 0 … n − 1
}

std::vector<double> TaskInstance::State() const {
  std::vector<double> s(arm_->q().data(), arm_->q().data() + robot::kArmJoints);
  s.push_back(arm_->width());
  for (int i = 0; i < world_->objects(); ++i)
    for (const double v : ObjectPose(i)) s.push_back(v);
  for (int i = 0; i < world_->objects(); ++i)
    if (liquids_->is_container(i)) s.push_back(liquids_->volume_ml(i));
  return s;
}

std::array<double, 7> TaskInstance::ObjectPose(int i) const {
  const Eigen::Isometry3f p = world_->Pose(i);
  const Eigen::Quaternionf q(p.linear());
  return {p.translation().x(), p.translation().y(), p.translation().z(), q.w(), q.x(), q.y(), q.z()};
}

const TaskSpec& FindTask(const std::string& name) {
  std::vector<std::string> names;
  for (const auto& t : Tasks()) {
    if (t->name() == name) return *t;
    names.push_back(t->name());
  }
  FailUnknownName("task", name, names);
}

std::string TaskSpec::SettingKey() const {
  return "variation=" + variation() + "\noperator=" + Name(operator_style_) +
         "\ndemonstrator=" + std::to_string(ScriptedDemonstrator::kVersion);
}

const TaskSpec& FindTask(const std::string& name, const TaskSetting& setting) {
  const TaskSpec& base = FindTask(name);
  const std::vector<std::string> variations = base.variations();
  const std::string variation = setting.variation.empty() ? variations.front() : setting.variation;
  if (std::find(variations.begin(), variations.end(), variation) == variations.end())
    FailUnknownName("variation of " + name, variation, variations);
  const OperatorStyle style = ParseOperatorStyle(setting.operator_style);
  if (variation == base.variation() && style == base.operator_style()) return base;
  // One spec per setting, for the program's life: rollouts and stages hold references to it.
  static std::mutex mutex;
  static std::map<std::string, std::unique_ptr<TaskSpec>> made;
  const std::lock_guard lock(mutex);
  std::unique_ptr<TaskSpec>& spec = made[name + "|" + variation + "|" + Name(style)];
  if (!spec) {
    for (auto& t : AllTasks())
      if (t->name() == name) spec = std::move(t);
    spec->variation_ = variation;
    spec->operator_style_ = style;
  }
  return *spec;
}

}  // namespace g2p::tasks
