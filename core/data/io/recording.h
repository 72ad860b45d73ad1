// Gameplay recordings, schema g2p.recording/1 (docs/formats.md): one HDF5 file per play session at
// 30 Hz with head camera, two 26-joint OpenXR hands, object poses and fill levels, game-side
// grasp events, recipe progress, and (from the simulator only) ground truth.
//
// WriteRecording validates, then writes atomically. ReadRecording refuses a file that does not
// meet the schema with a message naming the file, the dataset and the first bad frame; a
// recording with tracking dropouts is valid (untracked frames are masked, never interpolated).
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

namespace g2p {

inline constexpr const char* kRecordingSchema = "g2p.recording/1";
inline constexpr int kHandJoints = 26;  // OpenXR XR_EXT_hand_tracking order, 0 = palm

struct GraspEvent {  // /events
  uint32_t frame = 0;
  uint8_t hand = 0;  // 0 left, 1 right
  int32_t object = -1;
  uint8_t kind = 0;  // 0 grasp, 1 release
};

struct SubtaskDone {  // /progress/done
  int16_t subtask = 0;
  uint32_t frame = 0;
  uint8_t predicate = 0;  // 0 spatial, 1 count, 2 volume
  uint8_t success = 0;
};

struct TrueContact {  // /truth/contacts
  uint8_t hand = 0;
  int32_t object = -1;
  uint32_t t_contact = 0, t_release = 0;
  std::array<double, 3> point{};  // world contact point
};

// The game layer's stream (/game): prompts, unlocks, story beats and feedback, each at a frame.
struct GameEvent {
  enum Kind : uint8_t { kPrompt = 0, kUnlock = 1, kStory = 2, kFeedback = 3 };
  uint32_t frame = 0;
  uint8_t kind = kPrompt;
  std::string en, zh;
};

struct HandStream {
  std::vector<float> joints;      // [T, 26, 7]: position xyz + quaternion wxyz per joint
  std::vector<uint8_t> tracked;   // [T]
  std::vector<double> true_palm;  // [T, 7] or empty (simulator only)
};

struct Recording {
  // attrs on /
  double fps = 30.0;
  std::string player, recipe, scene, language = "en";
  int64_t seed = 0;

  std::vector<double> time;       // [T] seconds, strictly increasing
  std::array<double, 9> K{};      // /camera/K, row-major
  int64_t width = 0, height = 0;  // attrs of /camera/K
  std::vector<double> T_wc;       // [T, 4, 4] world → camera, row-major
  HandStream left, right;
  std::vector<std::string> object_names;  // [N]
  std::vector<float> object_poses;        // [T, N, 7]
  std::vector<float> fill;                // [T, N], NaN for non-vessels
  std::vector<float> capacity_ml;         // [N]
  std::vector<float> object_scale;        // [N] optional (attr scale of /objects/poses): size vs the catalogue
  std::vector<GraspEvent> events;
  std::vector<int16_t> subtask;  // [T]
  std::vector<SubtaskDone> done;
  std::vector<TrueContact> true_contacts;  // optional (simulator only)
  std::vector<GameEvent> game;             // optional: /game/{frame, kind, en, zh}

  int64_t frames() const { return static_cast<int64_t>(time.size()); }
  int64_t objects() const { return static_cast<int64_t>(object_names.size()); }
  const HandStream& hand(int h) const { return h == 0 ? left : right; }
};

// Throws g2p::Error("<source>: <dataset>: <what> (first bad frame f)") on the first violation.
void ValidateRecording(const Recording& r, const std::string& source);

void WriteRecording(const std::string& path, const Recording& r);
// A recording's length and seed without reading its streams (the file's schema is checked).
struct RecordingSummary {
  int64_t frames = 0, seed = 0;
};
RecordingSummary ReadRecordingSummary(const std::string& path);
Recording ReadRecording(const std::string& path);

}  // namespace g2p
