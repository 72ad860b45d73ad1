// The fuzzed readers (see targets.h) and their seed files.
#include "tests/fuzz/targets.h"

#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <map>

#include "core/data/gameplay/affordance_labels.h"
#include "core/data/io/demos.h"
#include "core/data/io/recording.h"
#include "core/io/npy.h"
#include "core/io/safetensors.h"
#include "core/util/check.h"
#include "core/util/registry.h"
#include "tests/testing/demos.h"
#include "tests/testing/labels.h"
#include "tests/testing/recordings.h"

namespace g2p::fuzz {
namespace {

namespace fs = std::filesystem;

Tensor Ramp(const Shape& shape) {
  Tensor t = Tensor::Empty(shape);
  for (int64_t i = 0; i < t.numel(); ++i) t.data()[i] = 0.25f * static_cast<float>(i) - 1.0f;
  return t;
}

void NpySeeds(const std::string& dir) {
  SaveNpy(dir + "/f32.npy", Ramp({3, 4}));
  SaveNpy(dir + "/f16.npy", Ramp({2, 2, 2}), StorageType::kF16);
  SaveNpy(dir + "/scalar_row.npy", Ramp({1}));
}

void SafetensorsSeeds(const std::string& dir) {
  SaveSafetensors(dir + "/two.safetensors", {{"a.weight", Ramp({2, 3})}, {"b", Ramp({4})}});
  SaveSafetensors(dir + "/f16.safetensors", {{"w", Ramp({3, 3})}}, StorageType::kF16);
}

void DemosSeeds(const std::string& dir) {
  WriteDemos(dir + "/one.h5", testing::SmallDemos(1, 3, 4));
  WriteDemos(dir + "/two_no_next.h5", testing::SmallDemos(2, 2, 4), {.next_obs = false, .valid_fraction = 0.5});
}

void RecordingSeeds(const std::string& dir) {
  WriteRecording(dir + "/small.h5", testing::SmallRecording());
}

void LabelsSeeds(const std::string& dir) {
  WriteLabels(dir + "/small.h5", testing::SmallLabels());
  Labels no_sources = testing::SmallLabels();  // as an older g2p wrote them: no recordings' identity
  no_sources.sources.clear();
  WriteLabels(dir + "/no_sources.h5", no_sources);
}

// What the labels' users index and divide by without checking again.
void CheckLabels(const Labels& l) {
  const auto broken = [](const std::string& what) {
    throw std::logic_error("returned labels with " + what);
  };
  if (l.image_width <= 0 || l.image_height <= 0 || l.heatmap <= 0) broken("a non-positive image or heatmap size");
  if (!l.sources.empty() && l.sources.size() != l.recordings.size()) broken("sources not one per recording");
  for (const GraspLabel& g : l.grasps)
    if (g.recording >= l.recordings.size() || g.hand > 1) broken("a grasp naming a missing recording or hand");
  for (const FrameLabel& f : l.frames)
    if (f.grasp >= l.grasps.size() || f.recording >= l.recordings.size()) broken("a frame naming a missing grasp");
}

void ReadNpy(const std::string& path) {
  NpyShape(path);
  LoadNpy(path);
}
void ReadSafetensors(const std::string& path) {
  LoadSafetensors(path);
}
void ReadDemosFile(const std::string& path) {
  ReadDemos(path);
}
void ReadLabelsFile(const std::string& path) {
  CheckLabels(ReadLabels(path));
}
void ReadRecordingFile(const std::string& path) {
  ReadRecordingSummary(path);
  ReadRecording(path);
}

}  // namespace

const std::vector<Target>& Targets() {
  static const std::vector<Target> targets = [] {
    std::vector<Target> all = {
        {"npy", "npy", ReadNpy, NpySeeds},
        {"safetensors", "safetensors", ReadSafetensors, SafetensorsSeeds},
        {"demos", "h5", ReadDemosFile, DemosSeeds},
        {"recording", "h5", ReadRecordingFile, RecordingSeeds},
        {"labels", "h5", ReadLabelsFile, LabelsSeeds},
    };
    for (Target& t : ExperimentTargets()) all.push_back(std::move(t));
    return all;
  }();
  return targets;
}

const Target& FindTarget(const std::string& name) {
  std::vector<std::string> names;
  for (const Target& t : Targets()) {
    if (t.name == name) return t;
    names.push_back(t.name);
  }
  FailUnknownName("fuzz target", name, names);
}

std::string RunOne(const Target& t, const uint8_t* data, size_t size, std::string* refusal) {
  // One file per process and target, rewritten for each input: HDF5 reads only from files.
  static std::map<std::string, std::string> paths;
  std::string& path = paths[t.name];
  if (path.empty())
    path = (fs::temp_directory_path() / ("g2p_fuzz_" + std::to_string(::getpid()) + "_" + t.name + "." + t.extension))
               .string();
  std::ofstream(path, std::ios::binary | std::ios::trunc).write(reinterpret_cast<const char*>(data), size);
  try {
    t.read(path);
  } catch (const Error& e) {
    const std::string what = e.what();
    if (what.rfind("check failed", 0) == 0) return "an internal check failed instead of a refusal: " + what;
    if (refusal) *refusal = what;
  } catch (const std::exception& e) {
    return std::string("threw a non-g2p exception: ") + e.what();
  }
  return "";
}

}  // namespace g2p::fuzz
