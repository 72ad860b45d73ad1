// Volume-conserving pouring and ladling.
#include "sim_bullet/kitchen/liquid.h"

#include <cmath>
#include <limits>
#include <numbers>

#include "core/util/check.h"

namespace g2p::kitchen {
namespace {

constexpr double kFlowPerRadian = 3.0;   // fraction of capacity per second per radian past the angle
constexpr double kScoopPerSecond = 4.0;  // fraction of the ladle's capacity per second while dipped

}  // namespace

Liquids::Liquids(const KitchenWorld& w) : containers_(w.objects()) {
  for (int i = 0; i < w.objects(); ++i) {
    const ObjectKind& k = w.kind(i);
    const float s = w.spec(i).scale;
    Container& c = containers_[i];
    c.capacity_ml = k.capacity_ml * s * s * s;
    c.rim_radius = k.rim_radius * s;
    c.height = k.height * s;
    // The ladle's bowl sits at the end of its handle (objects.cc): its opening is there.
    if (k.category == Category::kTool && k.capacity_ml > 0) {
      c.opening = Eigen::Vector3f(0.03f * s, 0, 0);
      c.rim_radius = 0.03f * s;
      c.height = 0.03f * s;
    }
  }
}

double Liquids::fill(int i) const {
  return is_container(i) ? containers_[i].volume_ml / containers_[i].capacity_ml
                         : std::numeric_limits<double>::quiet_NaN();
}

void Liquids::Set(int i, double ml) {
  G2P_CHECK(is_container(i) && ml >= 0 && ml <= containers_[i].capacity_ml, i, ml, containers_[i].capacity_ml);
  containers_[i].volume_ml = ml;
}

double Liquids::total_ml() const {
  double t = spilled_ml_;
  for (const auto& c : containers_) t += c.volume_ml;
  return t;
}

double Liquids::PourAngle(int i, double fill) const {
  // Liquid at height ℓH in an upright cylinder of diameter D reaches the rim when the surface,
  // kept level, rises (H − ℓH) at the low side: tan θ = 2H(1 − ℓ) / D.
  const Container& c = containers_[i];
  return std::atan2(2.0 * c.height * (1.0 - std::clamp(fill, 0.0, 1.0)), 2.0 * std::max(1e-4f, c.rim_radius));
}

Liquids::Frame Liquids::WorldFrame(const KitchenWorld& w, int i) const {
  const Eigen::Isometry3f pose = w.Pose(i);
  return {pose * containers_[i].opening, pose.linear() * Eigen::Vector3f::UnitZ()};
}

int Liquids::Receiver(const KitchenWorld& w, int from, const Eigen::Vector3f& spout) const {
  int best = -1;
  float best_z = -1e9f;
  for (int j = 0; j < w.objects(); ++j) {
    if (j == from || !is_container(j)) continue;
    const Frame f = WorldFrame(w, j);
    if (f.up.z() < std::cos(0.8f)) continue;  // a container lying on its side catches nothing
    const Eigen::Vector3f rim = f.base + f.up * containers_[j].height;
    const float dxy = (spout - rim).head<2>().norm();
    // The stream falls straight down: the first upright opening beneath the spout catches it.
    if (dxy < containers_[j].rim_radius && spout.z() > rim.z() - 0.01f && rim.z() > best_z) {
      best = j;
      best_z = rim.z();
    }
  }
  return best;
}

void Liquids::Move(int from, int to, double ml) {
  if (ml <= 0) return;
  Container& a = containers_[from];
  ml = std::min(ml, a.volume_ml);
  a.volume_ml -= ml;
  if (to < 0) {
    spilled_ml_ += ml;
    return;
  }
  Container& b = containers_[to];
  const double room = b.capacity_ml - b.volume_ml;
  const double kept = std::min(ml, room);
  b.volume_ml += kept;
  b.inflow_ml += kept;
  spilled_ml_ += ml - kept;  // overflow
}

void Liquids::Step(const KitchenWorld& w, double dt) {
  for (int i = 0; i < w.objects(); ++i) {
    if (!is_container(i) || containers_[i].volume_ml <= 0) continue;
    const Frame f = WorldFrame(w, i);
    const double tilt = std::acos(std::clamp(static_cast<double>(f.up.z()), -1.0, 1.0));
    const double past = tilt - PourAngle(i, fill(i));
    if (past <= 0) continue;
    // The spout: the rim's lowest point, on the side the container leans toward.
    Eigen::Vector3f lean(f.up.x(), f.up.y(), 0);
    if (lean.norm() < 1e-6f) lean = Eigen::Vector3f::UnitX();
    lean.normalize();
    const Eigen::Vector3f spout = f.base + f.up * containers_[i].height + lean * containers_[i].rim_radius;
    Move(i, Receiver(w, i, spout), containers_[i].capacity_ml * kFlowPerRadian * past * dt);
  }
  // Ladles: a head dipped below a liquid surface, held upright, fills from that container.
  for (int i = 0; i < w.objects(); ++i) {
    if (!is_container(i) || w.kind(i).category != Category::kTool) continue;
    const Frame head = WorldFrame(w, i);
    if (head.up.z() < std::cos(0.6f) || containers_[i].volume_ml >= containers_[i].capacity_ml) continue;
    for (int j = 0; j < w.objects(); ++j) {
      if (j == i || !is_container(j) || containers_[j].volume_ml <= 0) continue;
      const Frame f = WorldFrame(w, j);
      const float surface = f.base.z() + static_cast<float>(fill(j)) * containers_[j].height;
      if ((head.base - f.base).head<2>().norm() < containers_[j].rim_radius && head.base.z() < surface &&
          head.base.z() > f.base.z() - 0.01f) {
        const double want = std::min(containers_[i].capacity_ml - containers_[i].volume_ml,
                                     containers_[i].capacity_ml * kScoopPerSecond * dt);
        const double got = std::min(want, containers_[j].volume_ml);
        containers_[j].volume_ml -= got;  // a transfer, not a pour: no spill path
        containers_[i].volume_ml += got;
        containers_[i].inflow_ml += got;
        break;
      }
    }
  }
}

}  // namespace g2p::kitchen
