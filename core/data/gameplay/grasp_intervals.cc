// Grasp intervals from finger curl.
#include "core/data/gameplay/grasp_intervals.h"

#include <algorithm>
#include <cmath>
#include <optional>
#include <utility>

#include "core/data/gameplay/finger_curl.h"
#include "core/util/check.h"

namespace g2p {
namespace {

using V3 = std::array<double, 3>;

V3 Palm(const HandStream& h, int64_t t) {  // joint 0 of the tracked stream
  const float* p = &h.joints[t * kHandJoints * 7];
  return {p[0], p[1], p[2]};
}
double Distance(const V3& a, const V3& b) {
  return std::hypot(a[0] - b[0], a[1] - b[1], a[2] - b[2]);
}

// Camera centre of frame t from world→camera T: c = −Rᵀ t.
V3 CameraCentre(const Recording& r, int64_t t) {
  const double* m = &r.T_wc[t * 16];
  V3 c{};
  for (int i = 0; i < 3; ++i) c[i] = -(m[0 + i] * m[3] + m[4 + i] * m[7] + m[8 + i] * m[11]);
  return c;
}

}  // namespace

double Percentile(std::vector<double> v, double p) {
  G2P_CHECK(!v.empty() && p >= 0 && p <= 100, v.size(), p);
  std::sort(v.begin(), v.end());
  const double rank = p / 100.0 * static_cast<double>(v.size() - 1);
  const size_t lo = static_cast<size_t>(std::floor(rank)), hi = std::min(lo + 1, v.size() - 1);
  return v[lo] + (rank - static_cast<double>(lo)) * (v[hi] - v[lo]);
}

std::pair<double, double> BimodalMeans(const std::vector<double>& v) {
  // Otsu on the sorted values: the split maximising the between-class variance.
  std::vector<double> s = v;
  std::sort(s.begin(), s.end());
  const size_t n = s.size();
  std::vector<double> prefix(n + 1, 0.0);
  for (size_t i = 0; i < n; ++i) prefix[i + 1] = prefix[i] + s[i];
  double best = -1, lo = s.front(), hi = s.back();
  for (size_t k = 1; k < n; ++k) {
    const double w0 = static_cast<double>(k) / n, m0 = prefix[k] / k, m1 = (prefix[n] - prefix[k]) / (n - k);
    const double between = w0 * (1 - w0) * (m1 - m0) * (m1 - m0);
    if (between > best) {
      best = between;
      lo = m0;
      hi = m1;
    }
  }
  return {lo, hi};
}

namespace {

// The fingers close while the hand decelerates onto the object: t_c is the palm-speed local
// minimum nearest the coarse onset (speed centred and averaged over 5 tracked frames, then the
// raw minimum within 2 frames of it). Nearest, not lowest: a lift that ends in a pause half a second later is often
// slower still on noisy tracking, and it is not the contact.
int64_t ContactFrame(const HandStream& hs, int64_t onset, int64_t end, const GraspConfig& c, double fps) {
  const int64_t T = static_cast<int64_t>(hs.tracked.size());
  const int64_t first = std::max<int64_t>(1, onset - static_cast<int64_t>(c.onset_search_before_s * fps));
  const int64_t last = std::min<int64_t>(end, onset + static_cast<int64_t>(c.onset_search_after_s * fps));
  auto speed = [&](int64_t s) -> double {  // centred difference, NaN where a neighbour is untracked
    if (s < 1 || s + 1 >= T || !hs.tracked[s - 1] || !hs.tracked[s + 1]) return std::nan("");
    return Distance(Palm(hs, s + 1), Palm(hs, s - 1)) * fps / 2.0;
  };
  std::vector<double> smooth;  // over [first − 1, last + 1]
  for (int64_t s = first - 1; s <= last + 1; ++s) {
    double sum = 0;
    int k = 0;
    for (int64_t d = -2; d <= 2; ++d)
      if (const double v = speed(s + d); !std::isnan(v)) sum += v, ++k;
    smooth.push_back(k > 0 ? sum / k : NAN);
  }
  int64_t tc = onset, slowest_at = onset;
  double slowest = INFINITY;
  int64_t best_gap = INT64_MAX;
  for (int64_t s = first; s <= last; ++s) {
    const double v = smooth[s - first + 1], before = smooth[s - first], after = smooth[s - first + 2];
    if (std::isnan(v)) continue;
    if (v < slowest) slowest = v, slowest_at = s;
    const bool minimum = !(before < v) && !(after < v);  // NaN neighbours do not disqualify
    if (minimum && std::abs(s - onset) < best_gap) best_gap = std::abs(s - onset), tc = s;
  }
  if (best_gap == INT64_MAX) tc = slowest_at;
  // Averaging blurs where the hand stops; the raw speed's first minimum nearby says it exactly.
  int64_t exact = tc;
  double exact_speed = INFINITY;
  for (int64_t s = std::max(first, tc - 2); s <= std::min(last, tc + 2); ++s)
    if (const double v = speed(s); v < exact_speed) exact = s, exact_speed = v;  // NaN compares false
  return exact;
}

}  // namespace

namespace {

// Did the game log a grasp (kind 0) by `hand` at a frame in [from, to]?
bool GameGrasped(const Recording& r, int hand, int64_t from, int64_t to) {
  for (const GraspEvent& e : r.events)
    if (e.kind == 0 && e.hand == hand && static_cast<int64_t>(e.frame) >= from && static_cast<int64_t>(e.frame) <= to)
      return true;
  return false;
}

// The curl thresholds of one hand: percentiles of its tracked curls, or fractions of the way from
// the open to the closed mode.
std::pair<double, double> CurlThresholds(const std::vector<double>& tracked_curls, const GraspConfig& c) {
  if (c.thresholds == GraspConfig::Thresholds::kBimodal) {
    const auto [open, closed] = BimodalMeans(tracked_curls);
    return {open + c.low_percentile / 100.0 * (closed - open), open + c.high_percentile / 100.0 * (closed - open)};
  }
  return {Percentile(tracked_curls, c.low_percentile), Percentile(tracked_curls, c.high_percentile)};
}

// t_r^kp: back from the end to the first frame with a plausible displacement and a still camera
// (−1: none).
int64_t KeypointFrame(const Recording& r, const HandStream& hs, int64_t tc, int64_t t_r, const GraspConfig& c,
                      double fps) {
  for (int64_t s = t_r; s > tc; --s) {
    const double cam = s > 0 ? Distance(CameraCentre(r, s), CameraCentre(r, s - 1)) * fps : 0.0;
    if (cam <= c.kp_max_camera_speed && Distance(Palm(hs, s), Palm(hs, tc)) <= c.kp_max_displacement_m) return s;
  }
  return -1;
}

// A closure [onset, end] of hand h through the rules, each rejection counted; the interval if kept.
std::optional<GraspInterval> IntervalOf(const Recording& r, int h, int64_t onset, int64_t end, bool dropout,
                                        const GraspConfig& c, GraspRuleCounts& n) {
  const HandStream& hs = r.hand(h);
  const double fps = r.fps;
  ++n.candidates;
  if (onset > 0 && !hs.tracked[onset - 1]) {  // reappeared closed: the closure happened unseen
    ++n.resumed_closed;
    return std::nullopt;
  }
  if (c.require_game_grasp && !r.events.empty() &&
      !GameGrasped(r, h, onset - static_cast<int64_t>(std::lround(c.game_grasp_slack_s * fps)), end)) {
    ++n.no_game_grasp;
    return std::nullopt;
  }
  const int64_t tc = ContactFrame(hs, onset, end, c, fps);
  GraspInterval g{h, static_cast<uint32_t>(tc), static_cast<uint32_t>(end), 0, false, dropout};
  if (end - tc + 1 < c.min_frames) {
    ++n.too_short;
    return std::nullopt;
  }
  const int64_t max_frames = static_cast<int64_t>(std::lround(c.max_seconds * fps));
  if (end - tc + 1 > max_frames) {
    g.t_r = static_cast<uint32_t>(tc + max_frames - 1);
    g.truncated = true;
  }
  // Pre-contact motion: where the palm was H_r before (the earliest tracked frame there).
  int64_t before = std::max<int64_t>(0, tc - static_cast<int64_t>(std::lround(c.lookback_s * fps)));
  while (before < tc && !hs.tracked[before]) ++before;
  if (Distance(Palm(hs, before), Palm(hs, tc)) < c.min_precontact_m) {
    ++n.low_motion;
    return std::nullopt;
  }
  const int64_t kp = KeypointFrame(r, hs, tc, g.t_r, c, fps);
  if (kp < 0) {
    ++n.no_keypoint;
    return std::nullopt;
  }
  g.t_r_kp = static_cast<uint32_t>(kp);
  n.truncated += g.truncated;
  n.cut_by_dropout += g.cut_by_dropout;
  ++n.kept;
  return g;
}

}  // namespace

std::vector<GraspInterval> DetectGraspIntervals(const Recording& r, const GraspConfig& c, GraspRuleCounts* counts) {
  GraspRuleCounts local;
  GraspRuleCounts& n = counts ? *counts : local;
  const int64_t T = r.frames();
  std::vector<GraspInterval> out;
  for (int h = 0; h < 2; ++h) {
    const HandStream& hs = r.hand(h);
    std::vector<double> curl(T, NAN), tracked_curls;
    for (int64_t t = 0; t < T; ++t)
      if (hs.tracked[t]) tracked_curls.push_back(curl[t] = FingerCurl(&hs.joints[t * kHandJoints * 7]));
    if (tracked_curls.size() < 2) continue;
    const auto [low, high] = CurlThresholds(tracked_curls, c);
    n.low_threshold[h] = low;
    n.high_threshold[h] = high;
    // Hysteresis: closed above `high`, open again below `low`; a dropout ends a closure.
    int64_t t = 0;
    while (t < T) {
      if (!hs.tracked[t] || curl[t] <= high) {
        ++t;
        continue;
      }
      const int64_t onset = t;
      int64_t end = t;
      bool dropout = false;
      while (end + 1 < T) {
        if (!hs.tracked[end + 1]) {
          dropout = true;
          break;
        }
        if (curl[end + 1] < low) break;
        ++end;
      }
      t = end + 1;
      if (const auto g = IntervalOf(r, h, onset, end, dropout, c, n)) out.push_back(*g);
    }
  }
  std::sort(out.begin(), out.end(), [](const GraspInterval& a, const GraspInterval& b) {
    return a.t_c != b.t_c ? a.t_c < b.t_c : a.hand < b.hand;
  });
  return out;
}

}  // namespace g2p
