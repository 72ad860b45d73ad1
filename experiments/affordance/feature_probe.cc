#include "experiments/affordance/feature_probe.h"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>
#include <set>

#include "core/data/analysis/first_close.h"
#include "core/data/io/demos.h"
#include "core/random/rng.h"
#include "core/util/check.h"
#include "learners/affordance/feature_cache.h"

namespace g2p::affordance {
namespace {

using Eigen::MatrixXd;
using Eigen::RowVectorXd;
using Mask = std::vector<bool>;
constexpr double kLambdas[] = {1e-1, 1, 10, 100, 1e3, 1e4};
constexpr double kPi = 3.14159265358979323846;

// Per row: the angle between predicted and true (cos kθ, sin kθ) folded by the symmetry (k > 0,
// degrees), or the distance between places (k = 0, mm).
std::vector<double> Errors(const MatrixXd& predicted, const MatrixXd& truth, int k) {
  std::vector<double> e(predicted.rows());
  for (Eigen::Index i = 0; i < predicted.rows(); ++i) {
    if (k == 0) {
      e[i] = 1000.0 * (predicted.row(i) - truth.row(i)).norm();
      continue;
    }
    const double d = std::atan2(predicted(i, 1), predicted(i, 0)) - std::atan2(truth(i, 1), truth(i, 0));
    e[i] = std::abs(std::atan2(std::sin(d), std::cos(d))) * 180.0 / kPi / k;
  }
  return e;
}

double Median(std::vector<double> v) {
  G2P_CHECK(!v.empty());
  std::sort(v.begin(), v.end());
  const size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

MatrixXd Rows(const MatrixXd& m, const Mask& mask, bool keep) {
  std::vector<Eigen::Index> idx;
  for (size_t i = 0; i < mask.size(); ++i)
    if (mask[i] == keep) idx.push_back(static_cast<Eigen::Index>(i));
  return m(idx, Eigen::placeholders::all);
}

std::vector<int> Rows(const std::vector<int>& v, const Mask& mask, bool keep) {
  std::vector<int> out;
  for (size_t i = 0; i < mask.size(); ++i)
    if (mask[i] == keep) out.push_back(v[i]);
  return out;
}

// Ridge on standardised features through its dual (features outnumber frames): predictions of
// x_test for every strength of kLambdas from one eigendecomposition of the Gram matrix.
std::vector<MatrixXd> RidgePredictions(const MatrixXd& x_train, const MatrixXd& y_train, const MatrixXd& x_test) {
  const RowVectorXd mu = x_train.colwise().mean();
  const RowVectorXd sd = ((x_train.rowwise() - mu).array().square().colwise().mean().sqrt() + 1e-6).matrix();
  const MatrixXd a = ((x_train.rowwise() - mu).array().rowwise() / sd.array()).matrix();
  const MatrixXd b = ((x_test.rowwise() - mu).array().rowwise() / sd.array()).matrix();
  const RowVectorXd y_mean = y_train.colwise().mean();
  const Eigen::SelfAdjointEigenSolver<MatrixXd> eig(a * a.transpose());
  const MatrixXd cross = (b * a.transpose()) * eig.eigenvectors();
  const MatrixXd projected = eig.eigenvectors().transpose() * (y_train.rowwise() - y_mean);
  std::vector<MatrixXd> out;
  for (const double lambda : kLambdas) {
    const MatrixXd scaled = (projected.array().colwise() / (eig.eigenvalues().array() + lambda)).matrix();
    out.push_back((cross * scaled).rowwise() + y_mean);
  }
  return out;
}

// Folds by demo: the distinct episodes in a seeded order, split into n parts whose sizes differ
// by at most one (the first ones larger); a mask over the rows per fold.
std::vector<Mask> FoldsOf(const std::vector<int>& episodes, int n, uint64_t seed) {
  const std::set<int> distinct(episodes.begin(), episodes.end());
  std::vector<int> ids(distinct.begin(), distinct.end());
  Rng rng(seed, 0xf01d);
  for (size_t i = ids.size(); i > 1; --i) std::swap(ids[i - 1], ids[rng.Integer(0, static_cast<int64_t>(i))]);
  std::vector<Mask> folds;
  size_t start = 0;
  for (int f = 0; f < n; ++f) {
    const size_t size = ids.size() / n + (static_cast<size_t>(f) < ids.size() % n ? 1 : 0);
    const std::set<int> in(ids.begin() + start, ids.begin() + start + size);
    start += size;
    Mask m(episodes.size());
    for (size_t i = 0; i < episodes.size(); ++i) m[i] = in.count(episodes[i]) > 0;
    folds.push_back(m);
  }
  return folds;
}

// Each fold's test errors, the strength chosen by the median error over inner folds of its
// training demos.
std::vector<double> CrossValidated(const MatrixXd& x, const MatrixXd& y, const std::vector<int>& episodes, int n,
                                   int k) {
  std::vector<double> errors;
  for (const Mask& test : FoldsOf(episodes, n, 0)) {
    const MatrixXd xt = Rows(x, test, false), yt = Rows(y, test, false);
    const std::vector<int> et = Rows(episodes, test, false);
    std::vector<std::vector<double>> inner(std::size(kLambdas));
    for (const Mask& v : FoldsOf(et, n - 1, 1)) {
      const std::vector<MatrixXd> p = RidgePredictions(Rows(xt, v, false), Rows(yt, v, false), Rows(xt, v, true));
      for (size_t l = 0; l < p.size(); ++l) {
        const std::vector<double> e = Errors(p[l], Rows(yt, v, true), k);
        inner[l].insert(inner[l].end(), e.begin(), e.end());
      }
    }
    size_t best = 0;
    for (size_t l = 1; l < inner.size(); ++l)
      if (Median(inner[l]) < Median(inner[best])) best = l;
    const std::vector<double> e = Errors(RidgePredictions(xt, yt, Rows(x, test, true))[best], Rows(y, test, true), k);
    errors.insert(errors.end(), e.begin(), e.end());
  }
  return errors;
}

std::vector<double> ConstantErrors(const MatrixXd& y, const std::vector<int>& episodes, int n, int k) {
  std::vector<double> errors;
  for (const Mask& test : FoldsOf(episodes, n, 0)) {
    const MatrixXd truth = Rows(y, test, true);
    const MatrixXd mean = Rows(y, test, false).colwise().mean().replicate(truth.rows(), 1);
    const std::vector<double> e = Errors(mean, truth, k);
    errors.insert(errors.end(), e.begin(), e.end());
  }
  return errors;
}

// [n, C, G, G] features average-pooled in p × p cells, one row per frame.
MatrixXd Pooled(const Tensor& f, int64_t p) {
  const int64_t n = f.size(0), c = f.size(1), g = f.size(2), cells = g / p;
  MatrixXd out = MatrixXd::Zero(n, c * cells * cells);
  const float* d = f.data();
  for (int64_t i = 0; i < n; ++i)
    for (int64_t ch = 0; ch < c; ++ch)
      for (int64_t y = 0; y < g; ++y)
        for (int64_t x = 0; x < g; ++x)
          out(i, (ch * cells + y / p) * cells + x / p) += d[((i * c + ch) * g + y) * g + x] / double(p * p);
  return out;
}

struct Probed {
  std::vector<int64_t> rows;  // of the cache
  std::vector<int> episodes;
  MatrixXd y;
};

// The rows to probe and each one's target; fails naming what is wrong.
Probed ProbedRows(const CachedSet& set, const std::string& cache_dir, const std::string& demos_path,
                  const std::vector<Demo>& demos, int object, const ProbeOptions& o) {
  const std::string prefix = std::filesystem::path(demos_path).filename().string() + "/demo_";
  const int64_t n = set.targets.size(0);
  const float* t = set.targets.data();
  std::map<int, int64_t> first;
  for (int64_t r = 0; r < n; ++r) {
    const int e = static_cast<int>(t[r * kTargetColumns + kEpisode]);
    const int64_t frame = static_cast<int64_t>(t[r * kTargetColumns + kFrame]);
    if (!first.count(e) || frame < first[e]) first[e] = frame;
  }
  Probed p;
  std::vector<std::array<double, 2>> targets;
  double most_turned = 0;
  int turned = 0;
  for (int64_t r = 0; r < n; ++r) {
    const int e = static_cast<int>(t[r * kTargetColumns + kEpisode]);
    const int64_t frame = static_cast<int64_t>(t[r * kTargetColumns + kFrame]);
    if (o.first_frames && frame != first[e]) continue;
    const std::string& name = set.episodes.at(e);
    const std::string number = name.rfind(prefix, 0) == 0 ? name.substr(prefix.size()) : "";
    const bool digits = !number.empty() && number.find_first_not_of("0123456789") == std::string::npos;
    const size_t i = digits && number.size() < 10 ? std::stoul(number) : demos.size();
    if (i >= demos.size()) G2P_FAIL(cache_dir, ": episode ", name, " is not in ", demos_path);
    const Demo& d = demos[i];
    const std::string where = Str(demos_path, " demo_", i);
    G2P_CHECK(frame >= 0 && frame < d.steps, where, frame, d.steps);
    const double turn =
        std::abs(analysis::HandTurn({d.ee_ori[0], d.ee_ori[1], d.ee_ori[2]},
                                    {d.ee_ori[frame * 3], d.ee_ori[frame * 3 + 1], d.ee_ori[frame * 3 + 2]}));
    most_turned = std::max(most_turned, turn);
    turned += turn >= 2.0;
    const analysis::Pose7 pose = analysis::ObjectPoseAt(d, frame, object, where);
    const double yaw = o.symmetry * analysis::ObjectYaw(pose) * kPi / 180.0;
    targets.push_back(o.target == "position" ? std::array<double, 2>{pose[0], pose[1]}
                                             : std::array<double, 2>{std::cos(yaw), std::sin(yaw)});
    p.rows.push_back(r);
    p.episodes.push_back(e);
  }
  if (o.first_frames && turned > 0)
    G2P_FAIL(cache_dir, ": ", turned, " demos' earliest cached frame shows the hand already turned (up to ",
             static_cast<int>(std::lround(most_turned)),
             "°): cache from the demos' start (g2p features --lookback 200)");
  const size_t distinct = std::set<int>(p.episodes.begin(), p.episodes.end()).size();
  if (distinct < static_cast<size_t>(o.folds))
    G2P_FAIL(cache_dir, ": ", distinct, " demos, fewer than --folds ", o.folds);
  p.y.resize(static_cast<Eigen::Index>(targets.size()), 2);
  for (size_t i = 0; i < targets.size(); ++i) p.y.row(i) << targets[i][0], targets[i][1];
  return p;
}

ProbeLine LineOf(const std::string& pooling, int64_t dims, const std::vector<double>& errors) {
  const double under =
      static_cast<double>(std::count_if(errors.begin(), errors.end(), [](double e) { return e < 10; }));
  return {pooling, dims, Median(errors), under / errors.size()};
}

}  // namespace

ProbeResult ProbeFeatures(const std::string& cache_dir, const std::string& demos_path, const ProbeOptions& o) {
  if (o.target != "yaw" && o.target != "position") G2P_FAIL("probe target '", o.target, "': expected yaw or position");
  if (o.folds < 3) G2P_FAIL("probe folds ", o.folds, ": expected at least 3 (inner folds choose the ridge)");
  if (o.target == "yaw" && o.symmetry < 1) G2P_FAIL("probe symmetry ", o.symmetry, ": expected at least 1");
  if (CacheKind(cache_dir) != "demos")
    G2P_FAIL(cache_dir, ": settings.kind is '", CacheKind(cache_dir),
             "', expected 'demos' (a cache made by g2p features --demos)");
  const CachedSet set = LoadCache(cache_dir);
  const DemosFile file = ReadDemos(demos_path, /*images=*/false);
  ProbeResult r;
  r.backbone = ReadCacheIndex(cache_dir).backbone;
  r.object = o.object >= 0 ? o.object : analysis::NearestObjectAtClose(file.demos, demos_path);
  const Probed p = ProbedRows(set, cache_dir, demos_path, file.demos, r.object, o);
  r.frames = static_cast<int64_t>(p.rows.size());
  r.demos = static_cast<int64_t>(std::set<int>(p.episodes.begin(), p.episodes.end()).size());
  const int k = o.target == "position" ? 0 : o.symmetry;
  const Tensor features = set.features.Gather(p.rows);
  const int64_t g = features.size(2);
  const std::vector<std::pair<std::string, int64_t>> poolings = {
      {"mean", g}, {"grid 4x4", g / 4}, {"grid 8x8", g / 8}, {Str("full ", g, "x", g), 1}};
  for (const auto& [name, cell] : poolings) {
    const MatrixXd x = Pooled(features, cell);
    r.lines.push_back(LineOf(name, x.cols(), CrossValidated(x, p.y, p.episodes, o.folds, k)));
  }
  r.lines.push_back(LineOf("constant", 0, ConstantErrors(p.y, p.episodes, o.folds, k)));
  return r;
}

std::string ProbeText(const ProbeResult& r, const ProbeOptions& o, const std::string& cache_dir) {
  const bool place = o.target == "position";
  std::string s =
      Str(cache_dir, " (", r.backbone, "): object ", r.object, ", ", r.frames, " frames of ", r.demos, " demos, ",
          o.folds, "-fold by demo, ", place ? std::string("position (x, y), ") : Str("yaw symmetry ", o.symmetry, ", "),
          o.first_frames ? "each demo's first frame" : "every cached frame", "\n");
  for (const ProbeLine& l : r.lines) {
    char line[160];
    std::snprintf(line, sizeof line, "  %-11s %6lld dims: %s error median %5.1f%s, under 10%s %3.0f %%\n",
                  l.pooling.c_str(), static_cast<long long>(l.dims), place ? "position" : "yaw", l.median,
                  place ? " mm" : "°", place ? " mm" : "°", 100 * l.under_10);
    s += line;
  }
  return s;
}

}  // namespace g2p::affordance
