// `g2p render`: an egocentric video of a recording, re-rendered from its state, with the hand
// skeletons, the tracking state and the current prompt drawn on it (OpenCV).
#include <opencv2/imgproc.hpp>

#include <cstdio>

#include "core/data/io/recording.h"
#include "core/io/atomic_file.h"
#include "core/io/output_lock.h"
#include "core/util/check.h"
#include "experiments/cli/command.h"
#include "experiments/cli/options.h"
#include "experiments/media/files.h"
#include "sim_bullet/kitchen/replay.h"
#include "sim_bullet/render/renderer.h"

namespace g2p::cli {
namespace {

// Bones of the OpenXR hand: each joint to its parent (wrist for metacarpals, palm for wrist).
constexpr int kParent[26] = {1, -1, 1, 2, 3, 4, 1, 6, 7, 8, 9, 1, 11, 12, 13, 14, 1, 16, 17, 18, 19, 1, 21, 22, 23, 24};

struct RenderArgs {
  std::string file, out;
  double from = 0.0, to = 1e9;
};

void DeclareRender(OptionBinder& o, RenderArgs& a) {
  o.Required("file", &a.file, "recording")
      .Required("out", &a.out, "video to write (.mp4)")
      .Add("from", &a.from, "start, seconds")
      .Add("to", &a.to, "end, seconds")
      .Positional("file", 1);
}

int RunRender(const RenderArgs& a, const GivenOptions&) {
  const std::string &in = a.file, &out = a.out;
  RefuseOverwritingInputs({out}, {in});
  const OutputLock lock = FileOutput(out, "out");
  const Recording r = ReadRecording(in);
  const kitchen::Replay replay(r);
  const int64_t from = std::max<int64_t>(0, static_cast<int64_t>(a.from * r.fps));
  const int64_t to = std::min<int64_t>(r.frames(), static_cast<int64_t>(a.to * r.fps));
  if (from >= to) throw UsageError("--from must be before --to and inside the recording");
  const int scale = 3;  // draw at 3× so the overlay is legible
  media::VideoFile video(out, r.fps, r.width * scale, r.height * scale);
  render::Rasterizer raster;
  render::Frame frame;
  size_t prompt = 0;
  for (int64_t t = from; t < to; ++t) {
    const render::Camera cam = replay.Camera(t);
    const std::vector<render::Instance> scene = replay.Scene(t);
    raster.Render(scene, cam, render::Lighting{}, frame, {0.6f, 0.7f, 0.8f});
    cv::Mat rgb(frame.height, frame.width, CV_8UC3, frame.rgb.data()), bgr, big;
    cv::cvtColor(rgb, bgr, cv::COLOR_RGB2BGR);
    cv::resize(bgr, big, cv::Size(), scale, scale, cv::INTER_NEAREST);
    for (int h = 0; h < 2; ++h) {
      const HandStream& hs = r.hand(h);
      const bool tracked = hs.tracked[t];
      std::vector<cv::Point> px(26);
      std::vector<bool> visible(26, false);
      for (int j = 0; j < 26; ++j) {
        const float* q = &hs.joints[(t * 26 + j) * 7];
        const Eigen::Vector3f c = cam.T_wc * Eigen::Vector3f(q[0], q[1], q[2]);
        if (c.z() <= 0.01f) continue;
        px[j] = cv::Point(static_cast<int>(scale * (cam.K(0, 0) * c.x() / c.z() + cam.K(0, 2))),
                          static_cast<int>(scale * (cam.K(1, 1) * c.y() / c.z() + cam.K(1, 2))));
        visible[j] = true;
      }
      const cv::Scalar colour = !tracked ? cv::Scalar(128, 128, 128)
                                : h == 0 ? cv::Scalar(255, 160, 60)
                                         : cv::Scalar(60, 200, 255);
      for (int j = 0; j < 26; ++j)
        if (kParent[j] >= 0 && visible[j] && visible[kParent[j]])
          cv::line(big, px[j], px[kParent[j]], colour, 2, cv::LINE_AA);
    }
    while (prompt + 1 < r.game.size() && r.game[prompt + 1].frame <= t) ++prompt;
    std::string text;
    for (size_t g = 0; g <= prompt && g < r.game.size(); ++g)
      if (r.game[g].kind == GameEvent::kPrompt && r.game[g].frame <= t) text = r.game[g].en;
    cv::rectangle(big, cv::Point(0, big.rows - 30), cv::Point(big.cols, big.rows), cv::Scalar(0, 0, 0), cv::FILLED);
    cv::putText(big, text, cv::Point(8, big.rows - 10), cv::FONT_HERSHEY_SIMPLEX, 0.5, cv::Scalar(255, 255, 255), 1,
                cv::LINE_AA);
    char clock[32];
    std::snprintf(clock, sizeof(clock), "%.1f s", r.time[t]);
    cv::putText(big, clock, cv::Point(8, 20), cv::FONT_HERSHEY_SIMPLEX, 0.5, cv::Scalar(255, 255, 255), 1, cv::LINE_AA);
    video.Write(big);
  }
  video.Finish();
  std::printf("wrote %s: %lld frames, %d×%d\n", out.c_str(), static_cast<long long>(to - from),
              static_cast<int>(r.width * scale), static_cast<int>(r.height * scale));
  return 0;
}

}  // namespace

Command RenderCommand() {
  return BoundCommand<RenderArgs>("render", "egocentric video of a recording with hand skeletons and prompts (mp4)",
                                  DeclareRender, RunRender);
}

G2P_REGISTER_COMMANDS(RenderCommand);

}  // namespace g2p::cli
