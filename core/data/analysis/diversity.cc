// Behavioural-diversity metrics.
#include "core/data/analysis/diversity.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>

#include "core/data/analysis/gmm.h"
#include "core/data/gameplay/grasp_intervals.h"

namespace g2p::analysis {
namespace {

using Eigen::Vector3d;

Eigen::Quaterniond Orientation(const float* pose) {
  return Eigen::Quaterniond(pose[3], pose[4], pose[5], pose[6]).normalized();
}

int NearestObject(const Recording& r, int64_t t, const Vector3d& palm) {
  int best = -1;
  double d = 1e30;
  for (int64_t i = 0; i < r.objects(); ++i) {
    const float* p = &r.object_poses[(t * r.objects() + i) * 7];
    const double e = (Vector3d(p[0], p[1], p[2]) - palm).norm();
    if (e < d) d = e, best = static_cast<int>(i);
  }
  return best;
}

// Hand position in a frame at the head that turns with its heading only.
Vector3d HeadingFrame(const Recording& r, int64_t t, const Vector3d& p) {
  Eigen::Matrix4d T;
  for (int i = 0; i < 16; ++i) T(i / 4, i % 4) = r.T_wc[t * 16 + i];
  const Eigen::Matrix3d R = T.topLeftCorner<3, 3>().transpose();  // camera → world
  const Vector3d eye = -R * T.topRightCorner<3, 1>();
  const Vector3d forward = R.col(2);
  const double yaw = std::atan2(forward.y(), forward.x());
  return Eigen::AngleAxisd(-yaw, Vector3d::UnitZ()) * (p - eye);
}

}  // namespace

void DiversityInput::Add(const DiversityInput& o) {
  for (const auto& [g, v] : o.approaches) approaches[g].insert(approaches[g].end(), v.begin(), v.end());
  positions.insert(positions.end(), o.positions.begin(), o.positions.end());
  grasps_per_episode.insert(grasps_per_episode.end(), o.grasps_per_episode.begin(), o.grasps_per_episode.end());
}

double ApproachSpread(const std::vector<Vector3d>& directions) {
  if (directions.empty()) return 0;
  Vector3d mean = Vector3d::Zero();
  for (const Vector3d& d : directions) mean += d.normalized();
  return 1.0 - (mean / static_cast<double>(directions.size())).norm();
}

double OccupancyEntropy(const std::vector<Vector3d>& points, int bins) {
  if (points.size() < 2) return 0;
  Vector3d lo, hi;
  for (int k = 0; k < 3; ++k) {
    std::vector<double> v;
    for (const Vector3d& p : points) v.push_back(p[k]);
    lo[k] = Percentile(v, 1);
    hi[k] = Percentile(v, 99);
  }
  std::vector<double> count(static_cast<size_t>(bins) * bins * bins, 0.0);
  double n = 0;
  for (const Vector3d& p : points) {
    int idx[3];
    for (int k = 0; k < 3; ++k) {
      const double span = std::max(hi[k] - lo[k], 1e-9);
      idx[k] = std::clamp(static_cast<int>((p[k] - lo[k]) / span * bins), 0, bins - 1);
    }
    count[(idx[0] * bins + idx[1]) * bins + idx[2]] += 1;
    n += 1;
  }
  double h = 0;
  for (double c : count)
    if (c > 0) h -= c / n * std::log(c / n);
  return h / std::log(static_cast<double>(count.size()));
}

bool ApproachDirection(const std::vector<Vector3d>& path, const std::vector<bool>& valid, int64_t contact,
                       double length, Vector3d* direction) {
  if (contact < 0 || contact >= static_cast<int64_t>(path.size()) || !valid[contact]) return false;
  for (int64_t t = contact - 1; t >= 0; --t) {
    if (!valid[t]) continue;
    const Vector3d d = path[contact] - path[t];
    if (d.norm() >= length) {
      *direction = d.normalized();
      return true;
    }
  }
  return false;
}

Diversity MeasureDiversity(const DiversityInput& in) {
  Diversity d;
  double spread = 0;
  for (const auto& [group, dirs] : in.approaches) {
    if (static_cast<int>(dirs.size()) < kMinApproachesPerGroup) {
      ++d.small_groups;
      continue;
    }
    ++d.groups;
    spread += ApproachSpread(dirs);
    d.unimodal_groups += ComponentsByBic(dirs) == 1;
  }
  d.approach_spread = d.groups ? spread / d.groups : 0;
  d.occupancy_entropy = OccupancyEntropy(in.positions);
  double grasps = 0;
  for (int g : in.grasps_per_episode) grasps += g;
  d.chain_length = in.grasps_per_episode.empty() ? 0 : grasps / static_cast<double>(in.grasps_per_episode.size());
  return d;
}

DiversityInput GameplayDiversity(const Recording& r, uint32_t rec, const Labels& labels) {
  DiversityInput out;
  const int64_t T = r.frames();
  std::array<std::vector<Vector3d>, 2> palm;
  std::array<std::vector<bool>, 2> valid;
  for (int h = 0; h < 2; ++h)
    for (int64_t t = 0; t < T; ++t) {
      const float* p = &r.hand(h).joints[t * kHandJoints * 7];
      palm[h].emplace_back(p[0], p[1], p[2]);
      valid[h].push_back(r.hand(h).tracked[t] != 0);
      if (valid[h].back()) out.positions.push_back(HeadingFrame(r, t, palm[h].back()));
    }
  // Episodes: a new recipe (the subtask index falls back) resets the kitchen.
  std::vector<int64_t> resets = {0};
  for (int64_t t = 1; t < T; ++t)
    if (r.subtask[t] < r.subtask[t - 1]) resets.push_back(t);
  out.grasps_per_episode.assign(resets.size(), 0);
  for (const GraspLabel& g : labels.grasps) {
    if (g.recording != rec) continue;
    const auto episode =
        std::upper_bound(resets.begin(), resets.end(), static_cast<int64_t>(g.t_c)) - resets.begin() - 1;
    ++out.grasps_per_episode[episode];
    Vector3d dir;
    if (!ApproachDirection(palm[g.hand], valid[g.hand], g.t_c, kApproachLengthM, &dir)) continue;
    const int object = g.object >= 0 ? g.object : NearestObject(r, g.t_c, palm[g.hand][g.t_c]);
    if (object < 0) continue;
    const float* pose = &r.object_poses[(static_cast<int64_t>(g.t_c) * r.objects() + object) * 7];
    out.approaches[r.object_names[object]].push_back(Orientation(pose).conjugate() * dir);
  }
  return out;
}

DiversityInput DemosDiversity(const DemosFile& f, const std::string& group) {
  DiversityInput out;
  for (const Demo& d : f.demos) {
    std::vector<Vector3d> path;
    for (int64_t t = 0; t < d.steps; ++t) path.emplace_back(d.ee_pos[3 * t], d.ee_pos[3 * t + 1], d.ee_pos[3 * t + 2]);
    out.positions.insert(out.positions.end(), path.begin(), path.end());
    const std::vector<bool> valid(path.size(), true);
    out.grasps_per_episode.push_back(static_cast<int>(d.grasps.size()));
    for (const DemoGrasp& g : d.grasps) {
      Vector3d dir;
      if (!ApproachDirection(path, valid, g.frame, kApproachLengthM, &dir)) continue;
      const auto& p = g.object_pose;
      out.approaches[group].push_back(Eigen::Quaterniond(p[3], p[4], p[5], p[6]).normalized().conjugate() * dir);
    }
  }
  return out;
}

}  // namespace g2p::analysis
