// `g2p play` and `g2p inspect`: simulated gameplay sessions and a human summary of a recording.
#include <atomic>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <mutex>

#include "core/data/gameplay/segment.h"
#include "core/data/io/recording.h"
#include "core/io/output_lock.h"
#include "core/parallel/parallel.h"
#include "experiments/cli/command.h"
#include "experiments/cli/options.h"
#include "experiments/pipeline/stages.h"
#include "sim_bullet/kitchen/recipes.h"
#include "sim_bullet/kitchen/session.h"

namespace g2p::cli {
namespace {

namespace fs = std::filesystem;

struct PlayArgs {
  int players = 2;
  double minutes = 1.0;
  uint64_t seed = 0;
  std::string out, layout, recipe;
};

void DeclarePlay(OptionBinder& o, PlayArgs& a) {
  o.Add("players", &a.players, "sessions, one player each")
      .Add("minutes", &a.minutes, "minutes of play per session")
      .Add("seed", &a.seed, "seed of the whole run")
      .Required("out", &a.out, "directory for the recordings")
      .Add("layout", &a.layout, "kitchen layout (default: varies by player)")
      .Add("recipe", &a.recipe, "play only this recipe (default: the campaign picks)");
}

int RunPlay(const PlayArgs& a, const GivenOptions&) {
  const int players = a.players;
  const double minutes = a.minutes;
  const uint64_t seed = a.seed;
  const std::string& out = a.out;
  if (players <= 0) throw UsageError("--players must be ≥ 1, got " + std::to_string(players));
  if (!(minutes > 0)) throw UsageError("--minutes must be > 0");
  constexpr double kFrameMinutes = 1.0 / (30 * 60);  // one frame at the recording's 30 Hz
  if (minutes < kFrameMinutes)
    throw UsageError(Str("--minutes ", minutes, " is less than one 30-Hz frame (at least ", kFrameMinutes, ")"));
  const OutputLock lock = OutputLock::Folder(out);  // two plays into one folder would mix their sessions
  const auto start = std::chrono::steady_clock::now();
  pipeline::PlayOptions o{players, minutes, seed, out, a.layout, a.recipe};
  pipeline::Play(o, [&](int n, int total, int64_t frames) {
    const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    ShowProgress(Str("play: ", n, "/", total, " sessions, ", frames, " frames, ", static_cast<int>(s * (total - n) / n),
                     " s left   "));
  });
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  EndProgress();
  std::printf("played %d sessions × %.2f min in %.1f s (%.0f× real time), recordings in %s\n", players, minutes, s,
              players * minutes * 60.0 / s, out.c_str());
  return 0;
}

struct FilesArgs {  // recordings, as positional arguments
  std::vector<std::string> files;
};

void DeclareFiles(OptionBinder& o, FilesArgs& a) {
  o.Required("files", &a.files, "recordings").Positional("files", -1);
}

int RunInspect(const FilesArgs& a, const GivenOptions&) {
  for (const std::string& path : a.files) {
    const Recording r = ReadRecording(path);
    std::printf("%s\n  player %s, scene %s, seed %lld, language %s\n  %.1f s, %lld frames at %.0f Hz, %lld objects\n",
                path.c_str(), r.player.c_str(), r.scene.c_str(), static_cast<long long>(r.seed), r.language.c_str(),
                r.time.back() - r.time.front() + 1.0 / r.fps, static_cast<long long>(r.frames()), r.fps,
                static_cast<long long>(r.objects()));
    std::printf("  recipes: %s\n", r.recipe.c_str());
    int ok[3] = {0, 0, 0}, all[3] = {0, 0, 0};
    for (const auto& d : r.done) {
      ++all[d.predicate];
      ok[d.predicate] += d.success;
    }
    std::printf("  subtasks done: %d/%d spatial, %d/%d count, %d/%d volume\n", ok[0], all[0], ok[1], all[1], ok[2],
                all[2]);
    int grasps[2] = {0, 0};
    for (const auto& e : r.events) grasps[e.hand] += e.kind == 0;
    std::printf("  grasps: %d left, %d right (%zu true contacts)\n", grasps[0], grasps[1], r.true_contacts.size());
    for (int h = 0; h < 2; ++h) {
      const auto& t = r.hand(h).tracked;
      int drops = 0, tracked = 0;
      for (size_t f = 0; f < t.size(); ++f) {
        tracked += t[f];
        drops += f > 0 && t[f - 1] && !t[f];
      }
      std::printf("  %s hand: tracked %.1f%% of frames, %d dropouts (%.2f/s)\n", h ? "right" : "left",
                  100.0 * tracked / t.size(), drops, drops / (r.frames() / r.fps));
    }
    int kinds[4] = {0, 0, 0, 0};
    for (const auto& g : r.game) ++kinds[g.kind];
    std::printf("  game: %d prompts, %d unlocks, %d story beats, %d feedback\n", kinds[0], kinds[1], kinds[2],
                kinds[3]);
  }
  return 0;
}

int RunSegment(const FilesArgs& a, const GivenOptions&) {
  const PrimitiveLookup lookup = [](const std::string& recipe, int k) -> std::string {
    const auto& subtasks = kitchen::FindRecipe(recipe).subtasks;
    if (k < 0 || k >= static_cast<int>(subtasks.size())) return "unknown";
    static const char* kNames[] = {"pick_place", "pour", "tool_use"};
    return kNames[static_cast<int>(subtasks[k].primitive)];
  };
  for (const std::string& path : a.files) {
    const Recording r = ReadRecording(path);
    const std::vector<Segment> segments = SegmentRecording(r, lookup);
    const std::string out = fs::path(path).replace_extension(".segments.csv").string();
    WriteSegmentsCsv(out, fs::path(path).filename().string(), segments);
    int ok = 0;
    for (const auto& s : segments) ok += s.success;
    std::printf("%s: %zu segments (%d successful) -> %s\n", path.c_str(), segments.size(), ok, out.c_str());
  }
  return 0;
}

}  // namespace

std::vector<Command> KitchenCommands() {
  return {BoundCommand<PlayArgs>("play", "simulated players play the kitchen replica; one g2p.recording/1 per session",
                                 DeclarePlay, RunPlay),
          BoundCommand<FilesArgs>("inspect", "summarise recordings: duration, recipes, subtasks, grasps, dropouts",
                                  DeclareFiles, RunInspect),
          BoundCommand<FilesArgs>("segment",
                                  "gameplay-driven segmentation: a CSV of subtask segments beside each recording",
                                  DeclareFiles, RunSegment)};
}

G2P_REGISTER_COMMANDS(KitchenCommands);

}  // namespace g2p::cli
