// The kitchen benchmark (see kitchen_workloads.h).
#include "experiments/bench/kitchen_workloads.h"

#include <chrono>
#include <nlohmann/json.hpp>
#include <sstream>

#include "core/parallel/parallel.h"
#include "experiments/bench/measure.h"
#include "sim_bullet/kitchen/replay.h"
#include "sim_bullet/kitchen/session.h"

namespace g2p::bench {

KitchenResults RunKitchenWorkloads(double min_seconds) {
  KitchenResults out;
  out.threads = MaxThreads();
  // Play: 2 sessions per thread of 1 simulated minute, repeated until min_seconds have passed.
  const int sessions = 2 * std::max(1, out.threads);
  Recording sample;
  double simulated = 0, wall = 0;
  int round = 0;
  while (wall < min_seconds || round == 0) {
    const auto start = std::chrono::steady_clock::now();
    std::vector<Recording> done(sessions);
    ParallelFor(sessions, 1, [&](int64_t lo, int64_t hi) {
      for (int64_t i = lo; i < hi; ++i) {
        kitchen::SessionConfig c;
        c.player = static_cast<int>(i);
        c.seed = 100 + round;
        c.minutes = 1.0;
        done[i] = kitchen::PlaySession(c);
      }
    });
    wall += std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    simulated += sessions * 60.0;
    if (round++ == 0) sample = std::move(done[0]);
  }
  out.play_realtime_factor = simulated / wall;
  // Render: the first session's frames, at 128×128.
  const kitchen::Replay replay(sample);
  constexpr int64_t kFrames = 256;
  out.render_fps_128 = ItemsPerSecond(
      [&] {
        ParallelFor(kFrames, 8, [&](int64_t lo, int64_t hi) {
          render::Rasterizer r;
          render::Frame f;
          for (int64_t i = lo; i < hi; ++i) {
            const int64_t t = (i * 7) % replay.frames();
            r.Render(replay.Scene(t), replay.Camera(t, 128, 128), render::Lighting{}, f);
          }
        });
      },
      kFrames, {.min_seconds = min_seconds});
  return out;
}

std::string ToJson(const KitchenResults& r) {
  return nlohmann::json{
      {"play_realtime_factor", r.play_realtime_factor}, {"render_fps_128", r.render_fps_128}, {"threads", r.threads}}
      .dump();
}

std::string ToTable(const KitchenResults& r) {
  std::ostringstream os;
  os.precision(1);
  os << std::fixed << "g2p bench kitchen (" << r.threads << " threads)\n"
     << "  play_realtime_factor  " << r.play_realtime_factor << "  × real time\n"
     << "  render_fps_128        " << r.render_fps_128 << "  frames/s\n";
  return os.str();
}

}  // namespace g2p::bench
