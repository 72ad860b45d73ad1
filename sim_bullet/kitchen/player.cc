// The simulated player: plans subtasks into timed actions and plays them frame by frame.
#include "sim_bullet/kitchen/player.h"

#include <cmath>
#include <limits>
#include <numbers>

#include "core/util/check.h"

namespace g2p::kitchen {
namespace {

using Eigen::Quaterniond;
using Eigen::Vector2d;
using Eigen::Vector3d;

constexpr double kFrame = 1.0 / 30.0;
constexpr double kOpenCurl = 0.08;
// A standing person works within about 55 cm of the feet, the torso a hand's width from a
// counter's edge, leaning further only when nothing nearer is free; the eyes come within 95 cm
// of the work by bending or crouching, down to 85 cm above the floor.
constexpr double kReachM = 0.55, kEyeToWorkM = 0.95, kLowestEyeM = 0.85;
constexpr double kBodyRadiusM = 0.15;

// Minimum-jerk profile s(τ) = 10τ³ − 15τ⁴ + 6τ⁵ (Flash & Hogan), τ ∈ [0, 1].
double MinJerk(double t) {
  t = std::clamp(t, 0.0, 1.0);
  return t * t * t * (10.0 + t * (-15.0 + 6.0 * t));
}

Vector3d V(const Eigen::Vector3f& v) {
  return v.cast<double>();
}

}  // namespace

struct Player::Action {
  enum class Kind { kWalk, kReach, kGrasp, kRelease, kWait, kTiltUntil, kStir } kind = Kind::kWait;
  int hand = 1;
  double seconds = 0.5;
  Vector3d palm = Vector3d::Zero();  // reach: target palm position
  Quaterniond q = Quaterniond::Identity();
  double curl_to = kOpenCurl, curl_from_fraction = 0.6;  // the curl changes over the last part of a reach
  Vector2d body = Vector2d::Zero();
  double yaw = 0, crouch = 0;  // walk: where to stand, facing, how far the eyes drop
  Vector3d gaze = Vector3d::Zero();
  bool has_gaze = false;
  int object = -1;
  // tilt-until: tilt about `axis` (world) at `rate` rad/s up to max_angle while keeping the
  // spout of `object` over `spout_goal`; stop when `until` holds, or after `seconds`.
  Vector3d axis = Vector3d::UnitY(), spout_goal = Vector3d::Zero();
  int receiver = -1;  // tilt-until: the spout goal follows this container's live rim
  double rate = 1.0, max_angle = 1.9;
  std::function<bool(const KitchenWorld&, const Liquids&)> until;
  // runtime
  double t = 0;
  bool started = false;
  Vector3d from_palm;
  Quaterniond from_q;
  double from_curl = 0, angle = 0;
  Vector2d from_body;
  double from_yaw = 0, from_crouch = 0;
};

PlayerStyle PlayerStyle::Sample(Rng& rng) {
  PlayerStyle s;
  s.dominant = rng.Uniform() < 0.12 ? Side::kLeft : Side::kRight;
  s.speed = rng.Uniform(0.75, 1.35);
  s.grip_curl = rng.Uniform(0.72, 0.98);
  s.eye_height = rng.Uniform(1.52, 1.78);
  s.mistake_rate = rng.Uniform(0.03, 0.12);
  s.explore_rate = rng.Uniform(0.05, 0.3);
  s.idle_rate = rng.Uniform(0.1, 0.35);
  // Each player favours a few approach modes (a sparse Dirichlet-like draw), so approaches
  // are multi-modal within a player and differ between players.
  double sum = 0;
  for (double& w : s.approach_weights) sum += (w = std::pow(rng.Uniform(), 2.0) + 0.02);
  for (double& w : s.approach_weights) w /= sum;
  return s;
}

Player::Player(PlayerStyle style, uint64_t seed, const Layout& layout)
    : style_(style), rng_(seed, 0x91a7), layout_(layout), models_{HandModel(Side::kLeft), HandModel(Side::kRight)} {
  dominant_ = style.dominant == Side::kLeft ? 0 : 1;
  const Station& start = layout.station("counter");
  state_.body = start.stand.cast<double>();
  state_.yaw = start.yaw;
  state_.gaze = V(start.work);
  for (int h = 0; h < 2; ++h) {
    state_.hands[h].curl.fill(0.15);
    state_.hands[h].wrist.linear() =
        PalmFacing(Vector3d(0, 0, -1), Vector3d(std::cos(state_.yaw), std::sin(state_.yaw), 0)).toRotationMatrix();
    const Vector3d palm = RestPalm(h);
    state_.hands[h].wrist.translation() =
        palm - state_.hands[h].wrist.linear() * Vector3d(h == 0 ? -0.004 : 0.004, 0, -0.055);
  }
}

Player::~Player() = default;

Vector3d Player::RestPalm(int hand) const {
  // In front of the torso at waist height, the arms relaxed: as VR players stand between actions.
  const Vector2d f(std::cos(state_.yaw), std::sin(state_.yaw)), left(-f.y(), f.x());
  const double side = hand == 0 ? 0.2 : -0.2;
  const Vector2d xy = state_.body + 0.3 * f + side * left;
  return Vector3d(xy.x(), xy.y(), style_.eye_height - state_.crouch - 0.62);
}

Quaterniond Player::PalmFacing(const Vector3d& approach, const Vector3d& fingers) const {
  // Hand frame: +y dorsal, −z along the fingers; the palm (−y) faces along the approach.
  const Vector3d y = -approach.normalized();
  Vector3d z = -(fingers - fingers.dot(y) * y);
  if (z.norm() < 1e-6) z = y.unitOrthogonal();
  z.normalize();
  Eigen::Matrix3d r;
  r << y.cross(z), y, z;
  return Quaterniond(r);
}

Vector3d Player::ApproachDirection(const Vector3d& object, bool top_ok) {
  // Modes relative to where the player faces: from the left, front, right, above, above-front.
  const Vector2d to = (object.head<2>() - state_.body).normalized();
  const Vector3d fwd(to.x(), to.y(), 0), left(-to.y(), to.x(), 0);
  const std::array<Vector3d, 5> modes = {(fwd - 0.8 * left).normalized(), fwd, (fwd + 0.8 * left).normalized(),
                                         Vector3d(0, 0, -1), (fwd - 1.4 * Vector3d::UnitZ()).normalized()};
  double u = rng_.Uniform() * (top_ok ? 1.0 : 1.0 - style_.approach_weights[3] - style_.approach_weights[4]);
  int mode = 0;
  for (; mode < 4; ++mode) {
    if (!top_ok && mode >= 3) {
      mode = 1;
      break;
    }
    if ((u -= style_.approach_weights[mode]) < 0) break;
  }
  // Within a mode, a person's hand comes in a little differently every time.
  Vector3d a = modes[mode] + Vector3d(Jitter(-0.15, 0.15), Jitter(-0.15, 0.15), Jitter(-0.1, 0.1));
  if (!top_ok) a.z() = std::min(a.z(), -0.05);
  return a.normalized();
}

void Player::WalkTo(const Vector3d& work) {
  const Station* best = &layout_.stations[0];
  for (const Station& s : layout_.stations)
    if ((V(s.work) - work).head<2>().norm() < (V(best->work) - work).head<2>().norm()) best = &s;
  // Stand a little differently at the station each time, within reach of the work.
  const Vector2d stand =
      StandWithinReach(best->stand.cast<double>() + Vector2d(Jitter(-0.12, 0.12), Jitter(-0.12, 0.12)), work);
  const double dist = (stand - state_.body).norm();
  Action a;
  a.kind = Action::Kind::kWalk;
  a.body = stand;
  const Vector2d d = work.head<2>() - stand;
  // Bend or crouch for low work (a pot on the floor, a shelf's bottom board).
  const double eye_to_work = std::sqrt(std::max(0.0, kEyeToWorkM * kEyeToWorkM - d.squaredNorm()));
  a.crouch = std::clamp(style_.eye_height - work.z() - eye_to_work, 0.0, style_.eye_height - kLowestEyeM);
  a.yaw = std::atan2(d.y(), d.x());
  a.seconds = (dist < 0.05 ? 0.3 : 0.6 + dist / 1.1) / style_.speed;
  a.gaze = work;
  a.has_gaze = true;
  actions_.push_back(a);
}

bool Player::BodyClear(const Vector2d& p) const {
  for (const Fixture& f : layout_.fixtures) {
    if (f.name == "floor" || f.centre.z() - f.half_extents.z() > 1.0f) continue;  // nothing to bump into
    const Vector2d lo = (f.centre - f.half_extents).head<2>().cast<double>();
    const Vector2d hi = (f.centre + f.half_extents).head<2>().cast<double>();
    if ((p.cwiseMax(lo).cwiseMin(hi) - p).norm() < kBodyRadiusM) return false;
  }
  return true;
}

Vector2d Player::StandWithinReach(const Vector2d& stand, const Vector3d& work) const {
  // The station's spot when the work is within reach from it; else the free spot nearest to it
  // on the smallest circle around the work that has one (stations are a counter long, and the
  // things on it are not all in front).
  const Vector2d target = work.head<2>();
  if ((target - stand).norm() <= kReachM) return stand;
  for (const double r : {0.85 * kReachM, kReachM, 1.2 * kReachM, 1.4 * kReachM}) {
    Vector2d best = stand;
    double best_d = std::numeric_limits<double>::infinity();
    for (int k = 0; k < 32; ++k) {
      const double phi = 2 * std::numbers::pi * k / 32;
      const Vector2d p = target + r * Vector2d(std::cos(phi), std::sin(phi));
      if ((p - stand).norm() < best_d && BodyClear(p)) {
        best = p;
        best_d = (p - stand).norm();
      }
    }
    if (std::isfinite(best_d)) return best;
  }
  return stand;
}

void Player::Reach(int hand, const Vector3d& palm, const Quaterniond& q, double seconds, double curl) {
  Action a;
  a.kind = Action::Kind::kReach;
  a.hand = hand;
  a.palm = palm;
  a.q = q;
  a.seconds = seconds / style_.speed;
  a.curl_to = curl;
  a.gaze = palm;
  a.has_gaze = true;
  actions_.push_back(a);
}

Quaterniond Player::GraspAt(int hand, int object, const Vector3d& grasp, const Vector3d& approach,
                            const Vector3d* fingers) {
  const Vector3d f =
      fingers ? *fingers
              : (approach.z() < -0.7 ? Vector3d(std::cos(state_.yaw), std::sin(state_.yaw), 0) : Vector3d(0, 0, -1));
  const Quaterniond q = PalmFacing(approach, f);
  const double dist = (grasp - RestPalm(hand)).norm();
  // Via a pre-grasp point 9–13 cm back along the approach: the last stretch is the approach.
  Reach(hand, grasp - approach * Jitter(0.09, 0.13), q, 0.45 + 0.5 * dist, 0.25);
  Reach(hand, grasp, q, Jitter(0.35, 0.55), style_.grip_curl);  // the fingers close as the hand arrives
  Action g;
  g.kind = Action::Kind::kGrasp;
  g.hand = hand;
  g.object = object;
  g.seconds = kFrame;
  actions_.push_back(g);
  return q;
}

void Player::ReleaseAt(int hand, const Vector3d& palm, const Quaterniond& q) {
  Reach(hand, palm, q, 0.5, style_.grip_curl);
  Action r;
  r.kind = Action::Kind::kRelease;
  r.hand = hand;
  r.seconds = kFrame;
  actions_.push_back(r);
  Reach(hand, palm + Vector3d(0, 0, 0.08), q, 0.35, kOpenCurl);  // the hand opens and withdraws
}

int Player::ChooseHand(const Vector3d& object) {
  // People reach with the nearer hand for things well off to one side, else mostly their dominant one.
  const Vector2d f(std::cos(state_.yaw), std::sin(state_.yaw)), left(-f.y(), f.x());
  const double side = (object.head<2>() - state_.body).dot(left);
  if (side > 0.15 && rng_.Uniform() < 0.7) return 0;
  if (side < -0.15 && rng_.Uniform() < 0.7) return 1;
  return rng_.Uniform() < 0.85 ? dominant_ : 1 - dominant_;
}

void Player::PlanPickPlace(const KitchenWorld& w, int object, const Vector3d& goal, bool mistake) {
  const int hand = ChooseHand(V(w.Pose(object).translation()));
  const ObjectKind& k = w.kind(object);
  const Vector3d origin = V(w.Pose(object).translation());
  const double radius = (k.rim_radius > 0 ? k.rim_radius + 0.01 : 0.03) * w.spec(object).scale;
  const double height = k.height * w.spec(object).scale;
  WalkTo(origin);
  const Vector3d a = ApproachDirection(origin, k.category != Category::kVessel || k.name == "bowl" || k.name == "cup");
  const bool top = a.z() < -0.7;
  const Vector3d grasp =
      top ? Vector3d(origin + Vector3d(0, 0, height + 0.02))
          : Vector3d(origin + Vector3d(0, 0, 0.6 * height) - Vector3d(a.x(), a.y(), 0).normalized() * radius);
  const Quaterniond q = GraspAt(hand, object, grasp, a);
  const Vector3d offset = grasp - origin;  // palm relative to the object's origin, kept while carried
  Reach(hand, grasp + Vector3d(0, 0, Jitter(0.12, 0.2)), q, 0.5, style_.grip_curl);  // lift
  Vector3d place = goal;
  if (mistake) place += Vector3d(Jitter(-0.25, 0.25), Jitter(-0.25, 0.25), 0);  // set down in the wrong spot
  WalkTo(place);
  Reach(hand, place + offset + Vector3d(0, 0, 0.1), q, 0.6 + 0.4 * (place - origin).norm(), style_.grip_curl);
  ReleaseAt(hand, place + offset, q);
}

void Player::PlanPour(const Subtask& s, const KitchenWorld& w, const Liquids& l, int source, int receiver) {
  const int hand = ChooseHand(V(w.Pose(source).translation()));
  const ObjectKind& k = w.kind(source);
  const Vector3d origin = V(w.Pose(source).translation());
  WalkTo(origin);
  const Vector3d a = ApproachDirection(origin, false);
  const Vector3d grasp =
      origin + Vector3d(0, 0, 0.5 * k.height) - Vector3d(a.x(), a.y(), 0).normalized() * (k.rim_radius + 0.015);
  const Quaterniond q = GraspAt(hand, source, grasp, a);
  Reach(hand, grasp + Vector3d(0, 0, Jitter(0.12, 0.2)), q, 0.5, style_.grip_curl);  // lift before walking
  const Vector3d rim = V(w.Pose(receiver).translation()) + Vector3d(0, 0, w.kind(receiver).height);
  WalkTo(rim);
  const Vector3d offset = grasp - origin;
  // Hold the vessel beside the receiver, its base a little above the receiver's rim.
  const Vector2d to_player = (state_.body - rim.head<2>()).normalized();
  const Vector3d beside =
      rim + Vector3d(to_player.x(), to_player.y(), 0) * (0.06 + k.height * 0.4) + Vector3d(0, 0, 0.04);
  // Up and over, then down beside the receiver: carried low, the vessel would sweep it away.
  Reach(hand, Vector3d(beside.x(), beside.y(), std::max(beside.z(), grasp.z()) + 0.15) + offset, q, 0.8,
        style_.grip_curl);
  Reach(hand, beside + offset, q, 0.5, style_.grip_curl);
  Action t;
  t.receiver = receiver;
  t.kind = Action::Kind::kTiltUntil;
  t.hand = hand;
  t.object = source;
  t.axis = Vector3d(0, 0, 1).cross(Vector3d(-to_player.x(), -to_player.y(), 0)).normalized();
  t.spout_goal = rim + Vector3d(0, 0, 0.03);
  t.rate = 0.9 * style_.speed;
  t.seconds = 12.0;
  const double start = l.inflow_ml(receiver), want = s.volume_ml * Jitter(1.0, 1.25);  // people over-pour a bit
  t.until = [receiver, start, want](const KitchenWorld&, const Liquids& liq) {
    return liq.inflow_ml(receiver) - start >= want;
  };
  t.gaze = rim;
  t.has_gaze = true;
  actions_.push_back(t);
  Reach(hand, beside + offset + Vector3d(0, 0, 0.05), q, 0.6, style_.grip_curl);  // back upright
  WalkTo(origin);
  Reach(hand, origin + offset + Vector3d(0, 0, 0.08), q, 0.7, style_.grip_curl);
  ReleaseAt(hand, origin + offset + Vector3d(0, 0, 0.01), q);
}

void Player::PlanLadle(const Subtask& s, const KitchenWorld& w, const Liquids& l, int ladle, int source, int receiver) {
  const int hand = dominant_;
  const Eigen::Isometry3d pose = w.Pose(ladle).cast<double>();
  WalkTo(pose.translation());
  const Vector3d handle = pose * Vector3d(-0.15, 0, 0.012);
  const Vector3d a = (Vector3d(0, 0, -1) + 0.3 * (pose.linear() * Vector3d::UnitY())).normalized();
  const Vector3d along = pose.linear() * Vector3d::UnitX();
  const Quaterniond q = GraspAt(hand, ladle, handle + Vector3d(0, 0, 0.02), a, &along);
  const Vector3d head_offset = (handle + Vector3d(0, 0, 0.02)) - pose * Vector3d(0.03, 0, 0);  // palm − ladle head
  const Vector3d pot = V(w.Pose(source).translation()), bowl = V(w.Pose(receiver).translation());
  WalkTo(pot);
  for (int scoop = 0; scoop < 3; ++scoop) {
    Reach(hand, pot + Vector3d(0, 0, w.kind(source).height + 0.08) + head_offset, q, 0.7, style_.grip_curl);
    // Dip just under the surface, wherever it is: a nearly empty pot needs a low scoop.
    const double depth = std::max(0.004, l.fill(source) * w.kind(source).height * w.spec(source).scale - 0.02);
    Reach(hand, pot + Vector3d(Jitter(-0.03, 0.03), Jitter(-0.03, 0.03), depth) + head_offset, q, 0.6,
          style_.grip_curl);
    Action wait;
    wait.kind = Action::Kind::kWait;
    wait.seconds = Jitter(0.6, 1.0);
    actions_.push_back(wait);
    Reach(hand, pot + Vector3d(0, 0, w.kind(source).height + 0.1) + head_offset, q, 0.6, style_.grip_curl);
    WalkTo(bowl);
    Action t;
    t.kind = Action::Kind::kTiltUntil;
    t.hand = hand;
    t.object = ladle;
    t.axis = (pose.linear() * Vector3d::UnitX()).normalized();
    t.spout_goal = bowl + Vector3d(0, 0, w.kind(receiver).height + 0.03);
    t.receiver = receiver;
    t.rate = 1.6 * style_.speed;
    t.seconds = 2.0;
    const double want = s.volume_ml;
    t.until = [ladle](const KitchenWorld&, const Liquids& liq) {
      return liq.volume_ml(ladle) <= 1e-6;
    };
    (void)want;
    Reach(hand, bowl + Vector3d(0, 0, w.kind(receiver).height + 0.06) + head_offset, q, 0.8, style_.grip_curl);
    actions_.push_back(t);
    WalkTo(pot);
  }
  Reach(hand, pose.translation() + Vector3d(0, 0, 0.1) + (handle + Vector3d(0, 0, 0.02) - pose.translation()), q, 0.8,
        style_.grip_curl);
  ReleaseAt(hand, handle + Vector3d(0, 0, 0.03), q);
}

void Player::PlanStir(const KitchenWorld& w, int tool, int target) {
  const int hand = dominant_;
  const Eigen::Isometry3d pose = w.Pose(tool).cast<double>();
  WalkTo(pose.translation());
  const Vector3d handle = pose * Vector3d(-0.12, 0, 0.012);
  const Vector3d a = (Vector3d(0, 0, -1) + 0.25 * (pose.linear() * Vector3d::UnitY())).normalized();
  const Vector3d along = pose.linear() * Vector3d::UnitX();
  const Quaterniond q = GraspAt(hand, tool, handle + Vector3d(0, 0, 0.02), a, &along);
  const Vector3d tip_offset = (handle + Vector3d(0, 0, 0.02)) - pose * Vector3d(0.05, 0, 0);
  const Vector3d into = V(w.Pose(target).translation()) + Vector3d(0, 0, 0.03);
  WalkTo(into);
  Reach(hand, into + tip_offset + Vector3d(0, 0, 0.08), q, 0.7, style_.grip_curl);
  Action stir;
  stir.kind = Action::Kind::kStir;
  stir.hand = hand;
  stir.palm = into + tip_offset;
  stir.q = q;
  stir.seconds = Jitter(1.5, 2.5) / style_.speed;
  stir.gaze = into;
  stir.has_gaze = true;
  actions_.push_back(stir);
  ReleaseAt(hand, into + tip_offset + Vector3d(0, 0, 0.02), q);
}

void Player::PlanExplore(const KitchenWorld& w) {
  // Pick something up, look at it, put it back: the incidental play gameplay is full of.
  const int i = static_cast<int>(rng_.Integer(0, w.objects()));
  if (w.held(i) || w.kind(i).mass_kg > 1.0f) return;
  const Vector3d origin = V(w.Pose(i).translation());
  PlanPickPlace(w, i, origin + Vector3d(Jitter(-0.05, 0.05), Jitter(-0.05, 0.05), 0), false);
}

void Player::Begin(const Subtask& s, const KitchenWorld& w, const Liquids& l) {
  G2P_CHECK(actions_.empty(), "Begin while busy");
  if (rng_.Uniform() < style_.idle_rate) {
    Action idle;
    idle.kind = Action::Kind::kWait;
    idle.seconds = Jitter(0.5, 2.0);
    idle.gaze = V(layout_.stations[rng_.Integer(0, layout_.stations.size())].work) + Vector3d(0, 0, Jitter(0, 0.8));
    idle.has_gaze = true;
    actions_.push_back(idle);
  }
  if (rng_.Uniform() < style_.explore_rate) PlanExplore(w);
  const int object = ObjectOf(w, s.object == "ingredient" ? "tomato" : s.object);
  const int target = ObjectOf(w, s.target);
  switch (s.primitive) {
    case Primitive::kPickPlace: {
      int item = object;
      if (s.predicate == PredicateKind::kCount)  // the next ingredient not yet in the container
        for (int i = 0; i < w.objects(); ++i)
          if (w.kind(i).category == Category::kIngredient && !InContainer(w, i, target)) {
            item = i;
            break;
          }
      if (item < 0) return;
      Vector3d goal;
      if (target >= 0) {
        goal = V(w.Pose(target).translation()) + Vector3d(0, 0, 0.04);
      } else {
        // A free spot in the region; "the counter" is the part off the appliances and the cabinet.
        const Region& r = layout_.region(s.target);
        for (int attempt = 0; attempt < 30; ++attempt) {
          goal = Vector3d(Jitter(r.min.x() + 0.08, r.max.x() - 0.08), Jitter(r.min.y() + 0.08, r.max.y() - 0.08),
                          r.min.z() + 0.015);
          bool clear = true;
          if (s.target == "counter")
            for (const char* other : {"stove", "sink", "board_area", "cabinet_top"}) {
              const Region& o = layout_.region(other);
              clear = clear && !(goal.x() > o.min.x() - 0.1 && goal.x() < o.max.x() + 0.1 &&
                                 goal.y() > o.min.y() - 0.1 && goal.y() < o.max.y() + 0.1);
            }
          if (clear) break;
        }
      }
      PlanPickPlace(w, item, goal, rng_.Uniform() < style_.mistake_rate);
      break;
    }
    case Primitive::kPour:
      if (object >= 0 && target >= 0) PlanPour(s, w, l, object, target);
      break;
    case Primitive::kToolUse:
      if (s.object == "ladle" && object >= 0 && target >= 0) {
        PlanLadle(s, w, l, object, ObjectOf(w, s.source), target);
      } else if (object >= 0 && target >= 0) {
        PlanStir(w, object, target);
      }
      break;
  }
}

Vector3d Player::PalmOf(int h) const {
  return state_.hands[h].wrist * Vector3d(h == 0 ? -0.004 : 0.004, 0, -0.055);
}

void Player::SetPalm(int h, const Vector3d& palm, const Quaterniond& q) {
  state_.hands[h].wrist.linear() = q.toRotationMatrix();
  state_.hands[h].wrist.translation() = palm - q * Vector3d(h == 0 ? -0.004 : 0.004, 0, -0.055);
}

// Where an action starts from, taken at its first frame.
void Player::StartAction(Action& a) {
  a.started = true;
  a.from_palm = PalmOf(a.hand);
  a.from_q = Quaterniond(state_.hands[a.hand].wrist.linear());
  a.from_curl = state_.hands[a.hand].curl[1];
  a.from_body = state_.body;
  a.from_yaw = state_.yaw;
  a.from_crouch = state_.crouch;
}

void Player::StepWalk(const Action& a, double s) {
  const Vector2d body0 = state_.body;
  const double yaw0 = state_.yaw, crouch0 = state_.crouch;
  state_.body = a.from_body + s * (a.body - a.from_body);
  state_.yaw = a.from_yaw + s * std::remainder(a.yaw - a.from_yaw, 2 * std::numbers::pi);
  state_.crouch = a.from_crouch + s * (a.crouch - a.from_crouch);
  // The arms come along: both hands (and whatever they hold) move with the body.
  const Eigen::Isometry3d step = Eigen::Translation3d(state_.body.x(), state_.body.y(), crouch0 - state_.crouch) *
                                 Eigen::AngleAxisd(state_.yaw - yaw0, Vector3d::UnitZ()) *
                                 Eigen::Translation3d(-body0.x(), -body0.y(), 0);
  for (auto& hand : state_.hands) hand.wrist = step * hand.wrist;
}

bool Player::StepTilt(Action& a, KitchenWorld& w, Liquids& l, bool done) {
  a.angle = std::min(a.max_angle, a.angle + a.rate * kFrame);
  const Quaterniond q = Quaterniond(Eigen::AngleAxisd(a.angle, a.axis)) * a.from_q;
  SetPalm(a.hand, PalmOf(a.hand), q);
  // Keep the lip over the receiver: move the hand by the spout's error, as a person would.
  if (a.object >= 0) {
    const Eigen::Isometry3d obj = state_.hands[a.hand].wrist * grip_[a.hand];
    const Vector3d up = obj.linear() * Vector3d::UnitZ();
    Vector3d lean(up.x(), up.y(), 0);
    if (lean.norm() > 1e-6) lean.normalize();
    const ObjectKind& k = w.kind(a.object);
    const Vector3d opening = k.category == Category::kTool ? obj * Vector3d(0.03, 0, 0) : obj.translation();
    const Vector3d spout = opening + up * (k.category == Category::kTool ? 0.03 : k.height) + lean * k.rim_radius;
    // Horizontally toward the goal; vertically only up (a person never lowers the lip
    // into the receiver, nor the vessel into the counter).
    if (a.receiver >= 0)
      a.spout_goal = V(w.Pose(a.receiver).translation()) + Vector3d(0, 0, w.kind(a.receiver).height + 0.03);
    Vector3d error = a.spout_goal - spout;
    error.z() = std::max(0.0, error.z());
    SetPalm(a.hand, PalmOf(a.hand) + 0.3 * error, q);
    if (l.volume_ml(a.object) <= 1e-6) done = true;  // nothing left to pour
  }
  if (a.until && a.until(w, l)) done = true;
  if (done) a.seconds = a.t;
  return done;
}

// One frame of the front action at progress tau; returns whether it is finished.
bool Player::StepAction(Action& a, double tau, uint32_t frame, KitchenWorld& w, Liquids& l,
                        std::vector<Interaction>& log) {
  const double s = MinJerk(tau);
  bool done = a.t >= a.seconds - 1e-9;
  switch (a.kind) {
    case Action::Kind::kWalk:
      StepWalk(a, s);
      break;
    case Action::Kind::kReach: {
      SetPalm(a.hand, a.from_palm + s * (a.palm - a.from_palm), a.from_q.slerp(s, a.q));
      // Fingers change over the last part of the motion: closing before contact, as people do.
      const double c = std::clamp((tau - a.curl_from_fraction) / (1.0 - a.curl_from_fraction), 0.0, 1.0);
      for (double& curl : state_.hands[a.hand].curl) curl = a.from_curl + MinJerk(c) * (a.curl_to - a.from_curl);
      break;
    }
    case Action::Kind::kGrasp:
      state_.holding[a.hand] = a.object;
      grip_[a.hand] = state_.hands[a.hand].wrist.inverse() * w.Pose(a.object).cast<double>();
      log.push_back({frame, a.hand, a.object, true, PalmOf(a.hand)});
      break;
    case Action::Kind::kRelease: {
      const int o = state_.holding[a.hand];
      if (o >= 0) {
        w.Release(o);
        log.push_back({frame, a.hand, o, false, PalmOf(a.hand)});
      }
      state_.holding[a.hand] = -1;
      break;
    }
    case Action::Kind::kWait:
      break;
    case Action::Kind::kTiltUntil:
      done = StepTilt(a, w, l, done);
      break;
    case Action::Kind::kStir: {
      const double phase = 2 * std::numbers::pi * 1.5 * a.t;
      SetPalm(a.hand, a.palm + Vector3d(0.03 * std::cos(phase), 0.03 * std::sin(phase), 0.01 * std::sin(2 * phase)),
              a.q);
      break;
    }
  }
  return done;
}

// The free hand rests, swaying a little; held objects follow their hand.
void Player::RestFreeHands(uint32_t frame, KitchenWorld& w) {
  for (int h = 0; h < 2; ++h) {
    const bool active = !actions_.empty() && actions_.front().hand == h &&
                        actions_.front().kind != Action::Kind::kWalk && actions_.front().kind != Action::Kind::kWait;
    if (!active && state_.holding[h] < 0) {
      const Vector3d rest =
          RestPalm(h) + Vector3d(0.01 * std::sin(0.7 * frame * kFrame + h), 0, 0.01 * std::sin(0.5 * frame * kFrame));
      const Vector3d palm = PalmOf(h);
      SetPalm(h, palm + 0.15 * (rest - palm), Quaterniond(state_.hands[h].wrist.linear()));
      for (double& c : state_.hands[h].curl) c += 0.1 * (0.15 - c);
    }
    if (state_.holding[h] >= 0) w.Hold(state_.holding[h], (state_.hands[h].wrist * grip_[h]).cast<float>());
  }
}

void Player::Tick(uint32_t frame, KitchenWorld& w, Liquids& l, std::vector<Interaction>& log) {
  if (!actions_.empty()) {
    Action& a = actions_.front();
    if (!a.started) StartAction(a);
    a.t += kFrame;
    const double tau = std::min(1.0, a.t / std::max(kFrame, a.seconds));
    const bool done = StepAction(a, tau, frame, w, l, log);
    if (a.has_gaze) state_.gaze += 0.25 * (a.gaze - state_.gaze);  // the head follows with a lag
    if (done) actions_.pop_front();
  }
  RestFreeHands(frame, w);
}

}  // namespace g2p::kitchen
