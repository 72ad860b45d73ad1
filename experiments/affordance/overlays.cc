// Overlay pictures.
#include "experiments/affordance/overlays.h"

#include <opencv2/imgproc.hpp>

#include <cmath>
#include <filesystem>

#include "experiments/affordance/cache_frames.h"
#include "experiments/media/files.h"
#include "learners/affordance/evaluate.h"

namespace g2p::affordance {
namespace {

namespace fs = std::filesystem;
constexpr int kShow = 384;  // pixels of the picture

}  // namespace

nlohmann::json WriteOverlays(const AffordanceHeads& heads, const CachedSet& data, const std::vector<int64_t>& rows,
                             const std::string& cache_dir, const std::string& dir, const std::string& prefix, int count,
                             int peaks) {
  fs::create_directories(dir);
  CacheFrames frames(cache_dir);
  nlohmann::json paths = nlohmann::json::array();
  NoGradGuard no_grad;
  for (int k = 0; k < count && !rows.empty(); ++k) {
    const int64_t row = rows[rows.size() * k / count];
    const float* t = data.targets.data() + row * kTargetColumns;
    if (t[kVariant] != 0) continue;  // overlays show plain frames
    const HeadsOutput out = heads(Var(data.features.Gather({row})));
    std::vector<uint8_t> rgb =
        frames.Rgb(data.episodes[static_cast<size_t>(t[kEpisode])], static_cast<int64_t>(t[kFrame]));
    cv::Mat frame(128, 128, CV_8UC3, rgb.data()), bgr, big;
    cv::cvtColor(frame, bgr, cv::COLOR_RGB2BGR);
    cv::resize(bgr, big, cv::Size(kShow, kShow), 0, 0, cv::INTER_LINEAR);
    // The heatmap as probabilities, blended where it has mass.
    const float* logits = out.heatmap.value().data();
    float mx = logits[0];
    for (int c = 1; c < 4096; ++c) mx = std::max(mx, logits[c]);
    cv::Mat prob(64, 64, CV_32F);
    double sum = 0;
    for (int c = 0; c < 4096; ++c) sum += prob.at<float>(c / 64, c % 64) = std::exp(logits[c] - mx);
    cv::Mat heat8, heat_big, colour;
    prob.convertTo(heat8, CV_8U, 255.0 / 1.0);
    cv::resize(heat8, heat_big, cv::Size(kShow, kShow), 0, 0, cv::INTER_LINEAR);
    cv::applyColorMap(heat_big, colour, cv::COLORMAP_JET);
    for (int y = 0; y < kShow; ++y)
      for (int x = 0; x < kShow; ++x) {
        const double a = 0.6 * heat_big.at<uint8_t>(y, x) / 255.0;
        cv::Vec3b& p = big.at<cv::Vec3b>(y, x);
        const cv::Vec3b c = colour.at<cv::Vec3b>(y, x);
        for (int ch = 0; ch < 3; ++ch) p[ch] = static_cast<uint8_t>((1 - a) * p[ch] + a * c[ch]);
      }
    int best = 0;
    for (int c = 1; c < 4096; ++c)
      if (logits[c] > logits[best]) best = c;
    const double cell = kShow / 64.0;
    const cv::Point pred(static_cast<int>((best % 64 + 0.5) * cell), static_cast<int>((best / 64 + 0.5) * cell));
    const cv::Point truth(static_cast<int>(t[kU] * kShow), static_cast<int>(t[kV] * kShow));
    cv::circle(big, truth, 9, cv::Scalar(60, 220, 60), 2, cv::LINE_AA);
    // The readout's K peaks as yellow rings, the radius growing with the peak's strength.
    const Tensor readout = TopKReadout(out.heatmap, peaks, kReadoutWindow, kReadoutNms).value();
    for (int j = 0; j < peaks; ++j) {
      const float* q = readout.data() + 3 * j;
      const cv::Point at(static_cast<int>(q[0] * kShow), static_cast<int>(q[1] * kShow));
      cv::circle(big, at, 5 + static_cast<int>(20 * std::min(1.0f, q[2])), cv::Scalar(40, 230, 255), 1, cv::LINE_AA);
    }
    cv::drawMarker(big, pred, cv::Scalar(40, 40, 255), cv::MARKER_CROSS, 18, 2, cv::LINE_AA);
    char text[160];
    if (t[kSubgoalValid] > 0) {
      const float* d = out.subgoal.value().data();
      std::snprintf(text, sizeof(text), "sub-goal |d| label %.0f mm, predicted %.0f mm",
                    1000 * std::hypot(t[kSubgoal], t[kSubgoal + 1], t[kSubgoal + 2]),
                    1000 * std::hypot(d[0], d[1], d[2]));
      cv::putText(big, text, cv::Point(6, kShow - 10), cv::FONT_HERSHEY_SIMPLEX, 0.45, cv::Scalar(255, 255, 255), 1,
                  cv::LINE_AA);
    }
    std::snprintf(text, sizeof(text), "green: label  red: arg-max  yellow: %d peaks  (%s)", peaks, prefix.c_str());
    cv::putText(big, text, cv::Point(6, 16), cv::FONT_HERSHEY_SIMPLEX, 0.45, cv::Scalar(255, 255, 255), 1, cv::LINE_AA);
    const std::string path = (fs::path(dir) / (prefix + "_" + std::to_string(k) + ".png")).string();
    media::WriteImage(path, big);
    paths.push_back(path);
  }
  return paths;
}

}  // namespace g2p::affordance
