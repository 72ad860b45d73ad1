// The task-replica gallery: for each of the six tasks, the policy camera's first frame and the
// frame at success of a scripted rollout, side by side, one row per task, with the prompt.
// Usage: g2p_task_gallery OUT.png [SEED]
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <cstdio>
#include <string>

#include "sim_bullet/tasks/demonstrator.h"
#include "sim_bullet/tasks/rollout.h"

using namespace g2p;

namespace {

constexpr int kSize = 256;  // rendered larger than the policy's 128 so a person can see detail

cv::Mat Shot(tasks::TaskInstance& env) {
  render::Camera cam = env.spec().PolicyCamera(env);
  const float s = static_cast<float>(kSize) / cam.width;
  cam.K.row(0) *= s;
  cam.K.row(1) *= s;
  cam.width = cam.height = kSize;
  render::Frame f;
  env.Render(cam, f);
  cv::Mat rgb(kSize, kSize, CV_8UC3, f.rgb.data()), bgr;
  cv::cvtColor(rgb, bgr, cv::COLOR_RGB2BGR);
  return bgr.clone();
}

void Label(cv::Mat& m, const std::string& text, const cv::Scalar& colour) {
  cv::putText(m, text, cv::Point(6, 18), cv::FONT_HERSHEY_SIMPLEX, 0.45, cv::Scalar(0, 0, 0), 3, cv::LINE_AA);
  cv::putText(m, text, cv::Point(6, 18), cv::FONT_HERSHEY_SIMPLEX, 0.45, colour, 1, cv::LINE_AA);
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: %s OUT.png [SEED]\n", argv[0]);
    return 2;
  }
  const uint64_t seed = argc > 2 ? std::stoull(argv[2]) : 7;
  std::vector<cv::Mat> rows;
  for (const auto& task : tasks::Tasks()) {
    tasks::TaskInstance env(*task, seed);
    cv::Mat first = Shot(env);
    tasks::ScriptedDemonstrator policy(env, seed);
    const tasks::RolloutResult r = tasks::Rollout(env, policy, {});
    cv::Mat last = Shot(env);
    Label(first, task->name() + ": start", cv::Scalar(255, 255, 255));
    Label(last, r.success ? "success at step " + std::to_string(r.steps) : "no success",
          r.success ? cv::Scalar(80, 220, 80) : cv::Scalar(80, 80, 255));
    cv::Mat row;
    cv::hconcat(first, last, row);
    cv::Mat caption(24, row.cols, CV_8UC3, cv::Scalar(30, 30, 30));
    cv::putText(caption, "\"" + task->prompt() + "\"", cv::Point(6, 16), cv::FONT_HERSHEY_SIMPLEX, 0.42,
                cv::Scalar(230, 230, 230), 1, cv::LINE_AA);
    cv::vconcat(row, caption, row);
    rows.push_back(row);
  }
  // Two columns of three tasks: LIBERO-Goal replicas on the left, the real-robot ones on the right.
  cv::Mat left, right, grid;
  cv::vconcat(std::vector<cv::Mat>(rows.begin(), rows.begin() + 3), left);
  cv::vconcat(std::vector<cv::Mat>(rows.begin() + 3, rows.end()), right);
  cv::Mat gap(left.rows, 8, CV_8UC3, cv::Scalar(255, 255, 255));
  cv::hconcat(std::vector<cv::Mat>{left, gap, right}, grid);
  if (!cv::imwrite(argv[1], grid)) {
    std::fprintf(stderr, "%s: cannot write\n", argv[1]);
    return 1;
  }
  std::printf("wrote %s\n", argv[1]);
  return 0;
}
