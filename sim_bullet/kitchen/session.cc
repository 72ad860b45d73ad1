// A play session: scene resets, the subtask loop with predicates, the headset model, recording.
#include "sim_bullet/kitchen/session.h"

#include <cmath>
#include <memory>

#include "core/random/rng.h"
#include "sim_bullet/kitchen/game.h"
#include "sim_bullet/kitchen/player.h"
#include "sim_bullet/render/renderer.h"

namespace g2p::kitchen {
namespace {

using Eigen::Vector3d;
using Eigen::Vector3f;

constexpr double kFps = 30.0;
constexpr int kMaxAttempts = 3;

// The headset's hand tracking: correlated jitter while tracked; loss when the hand leaves the
// tracking cameras' field of view, goes too far, or is hidden behind a fixture.
class Headset {
 public:
  explicit Headset(uint64_t seed) : rng_(seed, 0x4e5a) {}
  bool Visible(const Layout& l, const Eigen::Isometry3d& head, const Vector3d& wrist) const {
    const Vector3d d = wrist - head.translation();
    const Vector3d forward = head.linear() * Vector3d::UnitZ();  // camera z
    if (d.norm() > 1.05 || d.normalized().dot(forward) < std::cos(75.0 * 3.14159 / 180.0)) return false;
    for (const Fixture& f : l.fixtures) {
      if (f.name == "floor" || f.name.rfind("wall", 0) == 0) continue;
      if (SegmentHitsBox(head.translation(), wrist, f.centre.cast<double>(), f.half_extents.cast<double>()))
        return false;
    }
    return true;
  }
  // Adds this frame's tracking error to the true joints.
  void Noise(int hand, std::array<Joint, kJoints>& joints) {
    for (int k = 0; k < 3; ++k) drift_[hand][k] = 0.85 * drift_[hand][k] + 0.0015 * rng_.Normal();
    for (Joint& j : joints) {
      j.position += Vector3d(drift_[hand][0], drift_[hand][1], drift_[hand][2]) +
                    0.0008 * Vector3d(rng_.Normal(), rng_.Normal(), rng_.Normal());
      j.orientation = (j.orientation *
                       Eigen::Quaterniond(Eigen::AngleAxisd(
                           0.01 * rng_.Normal(), Vector3d(rng_.Normal(), rng_.Normal(), rng_.Normal()).normalized())))
                          .normalized();
    }
  }

 private:
  static bool SegmentHitsBox(const Vector3d& a, const Vector3d& b, const Vector3d& c, const Vector3d& h) {
    // Slab test on the open segment (a, b), shrunk a little so touching a surface is not hiding behind it.
    double t0 = 0.02, t1 = 0.95;
    for (int k = 0; k < 3; ++k) {
      const double d = b[k] - a[k], lo = c[k] - h[k], hi = c[k] + h[k];
      if (std::abs(d) < 1e-12) {
        if (a[k] < lo || a[k] > hi) return false;
        continue;
      }
      double u = (lo - a[k]) / d, v = (hi - a[k]) / d;
      if (u > v) std::swap(u, v);
      t0 = std::max(t0, u);
      t1 = std::min(t1, v);
      if (t0 > t1) return false;
    }
    return true;
  }
  Rng rng_;
  std::array<std::array<double, 3>, 2> drift_{};
};

void AppendPose(const Joint& j, std::vector<float>& out) {
  const Eigen::Quaterniond q = j.orientation.normalized();
  const float v[7] = {static_cast<float>(j.position.x()), static_cast<float>(j.position.y()),
                      static_cast<float>(j.position.z()), static_cast<float>(q.w()),
                      static_cast<float>(q.x()),          static_cast<float>(q.y()),
                      static_cast<float>(q.z())};
  out.insert(out.end(), v, v + 7);
}

// Everything recorded about the session so far, and the tracker's memory.
struct Recorder {
  Recording r;
  std::array<std::vector<float>, 2> last_reported;  // what an untracked frame repeats
  std::array<int, 2> unseen = {0, 0};
  std::array<int, 2> open_contact = {-1, -1};  // true contact of a grasp not yet released
};

render::Camera HeadCamera(const PlayerState& p, double eye_height, const SessionConfig& c) {
  const Vector3d forward(std::cos(p.yaw), std::sin(p.yaw), 0);
  const Vector3d eye = Vector3d(p.body.x(), p.body.y(), eye_height - p.crouch) + 0.08 * forward;
  return render::MakeCamera(c.width, c.height, static_cast<float>(c.vertical_fov_deg),
                            render::LookAt(eye.cast<float>(), p.gaze.cast<float>()));
}

void RecordFrame(Recorder& rec, uint32_t frame, const Player& player, const KitchenWorld& w, const Liquids& l,
                 Headset& headset, int16_t subtask, const render::Camera& cam) {
  Recording& r = rec.r;
  r.time.push_back(frame / kFps);
  const Eigen::Matrix4f T = cam.T_wc.matrix();
  for (int i = 0; i < 4; ++i)
    for (int j = 0; j < 4; ++j) r.T_wc.push_back(T(i, j));
  const Eigen::Isometry3d head = cam.T_wc.inverse().cast<double>();
  for (int h = 0; h < 2; ++h) {
    HandStream& stream = h == 0 ? r.left : r.right;
    auto joints = player.hand_model(h).Joints(player.state().hands[h]);
    const Eigen::Quaterniond palm_q = joints[0].orientation.normalized();
    const double palm[7] = {joints[0].position.x(),
                            joints[0].position.y(),
                            joints[0].position.z(),
                            palm_q.w(),
                            palm_q.x(),
                            palm_q.y(),
                            palm_q.z()};
    stream.true_palm.insert(stream.true_palm.end(), palm, palm + 7);
    rec.unseen[h] = headset.Visible(w.layout(), head, joints[1].position) ? 0 : rec.unseen[h] + 1;
    const bool tracked = rec.unseen[h] <= 2;  // the headset predicts through a brief loss
    if (tracked || rec.last_reported[h].empty()) {
      headset.Noise(h, joints);
      std::vector<float> flat;
      for (const Joint& j : joints) AppendPose(j, flat);
      rec.last_reported[h] = std::move(flat);
    }
    stream.joints.insert(stream.joints.end(), rec.last_reported[h].begin(), rec.last_reported[h].end());
    stream.tracked.push_back(tracked ? 1 : 0);
  }
  for (int i = 0; i < w.objects(); ++i) {
    const Eigen::Isometry3f pose = w.Pose(i);
    const Eigen::Quaternionf q(pose.linear());
    const float v[7] = {
        pose.translation().x(), pose.translation().y(), pose.translation().z(), q.w(), q.x(), q.y(), q.z()};
    r.object_poses.insert(r.object_poses.end(), v, v + 7);
    r.fill.push_back(static_cast<float>(l.fill(i)));
  }
  r.subtask.push_back(subtask);
}

void LogInteractions(Recorder& rec, std::vector<Interaction>& log) {
  for (const Interaction& e : log) {
    rec.r.events.push_back({e.frame, static_cast<uint8_t>(e.hand), e.object, static_cast<uint8_t>(e.grasp ? 0 : 1)});
    if (e.grasp) {
      // A hand holds one thing: a grasp the game logs while the hand's last one is unreleased ends it.
      if (const int open = rec.open_contact[e.hand]; open >= 0) {
        TrueContact& last = rec.r.true_contacts[open];
        last.t_release = std::max(last.t_contact + 1, e.frame) - 1;  // the frame before, never before its onset
      }
      rec.r.true_contacts.push_back(
          {static_cast<uint8_t>(e.hand), e.object, e.frame, e.frame, {e.palm.x(), e.palm.y(), e.palm.z()}});
      rec.open_contact[e.hand] = static_cast<int>(rec.r.true_contacts.size()) - 1;
    } else if (rec.open_contact[e.hand] >= 0) {
      rec.r.true_contacts[rec.open_contact[e.hand]].t_release = e.frame;
      rec.open_contact[e.hand] = -1;
    }
  }
  log.clear();
}

// The session's objects: every catalogue kind, sizes and colours drawn once.
std::vector<ObjectSpec> SessionObjects(Rng& rng) {
  std::vector<ObjectSpec> specs;
  for (const ObjectKind& k : Catalog()) {
    ObjectSpec s;
    s.kind = k.name;
    s.scale = static_cast<float>(rng.Uniform(0.9, 1.1));
    s.colour = (k.colour.array() * static_cast<float>(rng.Uniform(0.85, 1.15))).min(1.0f);
    specs.push_back(s);
  }
  return specs;
}

// Puts a recipe's objects in their starting regions and scatters the rest on free surface.
void ResetScene(const Layout& layout, const Recipe& recipe, Rng& rng, std::vector<ObjectSpec>& specs) {
  std::vector<std::pair<Vector3f, float>> taken;
  for (ObjectSpec& s : specs) {
    const ObjectKind& k = FindKind(s.kind);
    std::string region = rng.Uniform() < 0.7 ? "counter" : "shelf";
    for (const auto& o : recipe.objects)
      if (o.kind == s.kind) region = o.region;
    const Region& r = layout.region(region);
    const float radius = 0.015f + s.scale * std::max(k.rim_radius + 0.012f, 0.05f);
    Vector3f p = 0.5f * (r.min + r.max);
    for (int attempt = 0; attempt < 300; ++attempt) {
      const Region& where = attempt < 150 ? r : layout.region("counter");  // a crowded region overflows to the counter
      const float x0 = where.min.x() + radius, x1 = std::max(x0, where.max.x() - radius);
      const float y0 = where.min.y() + radius, y1 = std::max(y0, where.max.y() - radius);
      p = Vector3f(static_cast<float>(rng.Uniform(x0, x1)), static_cast<float>(rng.Uniform(y0, y1)),
                   where.min.z() + 0.012f);
      bool free =
          !layout.region("cabinet_top").Contains(Vector3f(p.x(), p.y(), layout.region("cabinet_top").min.z() + 0.05f));
      // "On the counter" means off the stove, sink and cutting area, which are part of the
      // counter top: else a subtask like "put the bowl in the sink" could start already done.
      if (where.name == "counter")
        for (const char* appliance : {"stove", "sink", "board_area"}) {
          const Region& a = layout.region(appliance);
          free = free && !(p.x() > a.min.x() - radius && p.x() < a.max.x() + radius && p.y() > a.min.y() - radius &&
                           p.y() < a.max.y() + radius);
        }
      for (const auto& [q, rq] : taken) free = free && (p - q).head<2>().norm() > radius + rq;
      if (free) break;
    }
    taken.push_back({p, radius});
    s.pose =
        Eigen::Translation3f(p) * Eigen::AngleAxisf(static_cast<float>(rng.Uniform(-3.14, 3.14)), Vector3f::UnitZ());
  }
}

// A session in play: the player, the headset and the recording, advanced frame by frame.
struct SessionRun {
  const SessionConfig& c;
  const PlayerStyle& style;
  Player& player;
  Headset& headset;
  Recorder& rec;
  const uint32_t total;
  uint32_t frame = 0;
  std::vector<Interaction> log;

  // One 30 Hz frame: the player acts, physics and liquids advance, the frame is recorded.
  void Advance(KitchenWorld& world, Liquids& liquids, size_t subtask) {
    player.Tick(frame, world, liquids, log);
    world.Step(1.0 / kFps);
    liquids.Step(world, 1.0 / kFps);
    RecordFrame(rec, frame, player, world, liquids, headset, static_cast<int16_t>(subtask),
                HeadCamera(player.state(), style.eye_height, c));
    LogInteractions(rec, log);
  }

  // Subtask k until it holds, the player gives up (kMaxAttempts, a minute) or the session ends;
  // false when it failed.
  bool PlaySubtask(KitchenWorld& world, Liquids& liquids, size_t k, const Subtask& s) {
    Recording& r = rec.r;
    r.game.push_back({frame, GameEvent::kPrompt, s.prompt_en, s.prompt_zh});
    const int target = ObjectOf(world, s.target);
    const double inflow0 = target >= 0 ? liquids.inflow_ml(target) : 0.0;
    const uint32_t start = frame;
    int attempts = 0;
    bool satisfied = false, failed = false;
    while (frame < total && frame - start < 60 * kFps) {
      if (!player.Busy()) {
        if (satisfied || attempts >= kMaxAttempts) break;
        if (attempts > 0) r.game.push_back(Campaign::Hint(s.prompt_en, s.prompt_zh, frame));
        player.Begin(s, world, liquids);
        ++attempts;
        if (!player.Busy()) attempts = kMaxAttempts;  // nothing the player can do
      }
      Advance(world, liquids, k);
      if (!satisfied && Satisfied(s, {world, liquids, inflow0})) {
        satisfied = true;
        r.done.push_back({static_cast<int16_t>(k), frame, static_cast<uint8_t>(s.predicate), 1});
      }
      ++frame;
    }
    if (!satisfied && frame < total) {  // a subtask the session's end cut short is not a failure
      failed = true;
      r.done.push_back({static_cast<int16_t>(k), frame - 1, static_cast<uint8_t>(s.predicate), 0});
    }
    // A player still mid-action finishes it before the scene resets.
    while (player.Busy() && frame < total) {
      Advance(world, liquids, k);
      ++frame;
    }
    return !failed;
  }
};

// The recording's header: who plays where, the camera, the session's objects.
void WriteHeader(Recording& r, const SessionConfig& c, const Layout& layout, const Player& player,
                 const PlayerStyle& style, const std::vector<ObjectSpec>& specs) {
  char name[32];
  std::snprintf(name, sizeof(name), "p%02d", c.player);
  r.player = name;
  r.scene = layout.name;
  r.seed = static_cast<int64_t>(c.seed);
  r.language = c.player % 2 ? "zh" : "en";
  r.fps = kFps;
  const render::Camera cam0 = HeadCamera(player.state(), style.eye_height, c);
  for (int i = 0; i < 9; ++i) r.K[i] = cam0.K(i / 3, i % 3);
  r.width = c.width;
  r.height = c.height;
  for (const ObjectSpec& s : specs) {
    r.object_names.push_back(s.kind);
    r.capacity_ml.push_back(FindKind(s.kind).capacity_ml * s.scale * s.scale * s.scale);
    r.object_scale.push_back(s.scale);
  }
}

}  // namespace

Recording PlaySession(const SessionConfig& c) {
  Rng rng(c.seed, 1000 + static_cast<uint64_t>(c.player));
  Rng style_rng = rng.Fork(1), scene_rng = rng.Fork(2);
  const PlayerStyle style = PlayerStyle::Sample(style_rng);
  const Layout& layout = c.layout.empty() ? Layouts()[(c.seed + c.player) % Layouts().size()] : FindLayout(c.layout);
  Campaign campaign(c.seed * 7919 + static_cast<uint64_t>(c.player));
  Headset headset(c.seed * 31 + static_cast<uint64_t>(c.player));
  Player player(style, c.seed * 131 + static_cast<uint64_t>(c.player), layout);
  std::vector<ObjectSpec> specs = SessionObjects(scene_rng);
  Recorder rec;
  Recording& r = rec.r;
  WriteHeader(r, c, layout, player, style, specs);
  SessionRun run{c, style, player, headset, rec, static_cast<uint32_t>(std::lround(c.minutes * 60.0 * kFps)), 0, {}};
  while (run.frame < run.total) {
    const Recipe& recipe = FindRecipe(c.recipe.empty() ? campaign.NextRecipe() : c.recipe);
    r.recipe += (r.recipe.empty() ? "" : ",") + recipe.name;
    ResetScene(layout, recipe, scene_rng, specs);
    KitchenWorld world(layout, specs);
    Liquids liquids(world);
    for (const auto& o : recipe.objects)
      if (o.fill > 0) liquids.Set(world.Find(o.kind), o.fill * liquids.capacity_ml(world.Find(o.kind)));
    world.Step(0.3);  // let the reset scene settle before the player looks
    const uint32_t recipe_start = run.frame;
    bool all_done = true;
    for (size_t k = 0; k < recipe.subtasks.size() && run.frame < run.total; ++k)
      all_done &= run.PlaySubtask(world, liquids, k, recipe.subtasks[k]);
    const auto events = campaign.Finish(recipe.name, all_done, (run.frame - recipe_start) / kFps, run.frame - 1);
    r.game.insert(r.game.end(), events.begin(), events.end());
  }
  // A hold the session ended lasts to its last frame (not a one-frame contact at its onset).
  for (const int open : rec.open_contact)
    if (open >= 0) r.true_contacts[open].t_release = run.frame - 1;
  return r;
}

}  // namespace g2p::kitchen
