// Robot demonstrations in the robomimic/LIBERO HDF5 layout (docs/formats.md), so h5py- and
// robomimic-style readers open our files unchanged:
//   data/                      attrs total (Σ num_samples), env_args (JSON)
//   data/demo_<i>/             attrs num_samples (T), seed (ours: the task instance's)
//     actions (T,7) f64        Δxyz, Δaxis-angle in [−1, 1], gripper −1 open / +1 close
//     rewards (T) f64, dones (T) i64, states (T,S) f64
//     obs/agentview_rgb, obs/eye_in_hand_rgb (T,H,W,3) u8 (deflate-compressed per frame)
//     obs/ee_pos (T,3), obs/ee_ori (T,3) axis-angle, obs/gripper_states (T,2), obs/joint_states (T,J) f64,
//     obs/ee_states (T,6) (LIBERO's: position, axis-angle); next_obs/ the same streams one step on
//     affordance/ (ours)       one row per grasp: frame (G) u32, contact (G,3) f64 world,
//                              uv (G,2) f32 pixels in the policy camera, valid (G) u8,
//                              object_pose (G,7) f64 (grasped object, position + quaternion wxyz);
//                              attrs camera (the obs stream uv is in: agentview), sensor (which
//                              camera that stream is: agentview, or head for the robot replicas);
//                              object_centroids (T,M,3) f32, optional: per step and object of the
//                              world, the mean of its pixels in the policy camera's id mask as
//                              u, v ∈ [0,1] and its pixel count (0: not in view, u = v = 0)
//   mask/train, mask/valid     demo names (robomimic's filter keys)
//   data attrs also g2p_format, macros_image_convention, num_demos, env_name, problem_info (JSON)
// Writing is atomic; reading validates shapes and values and names the file and dataset.
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace g2p {
namespace h5 {
class Handle;
}

// LIBERO's OSC_POSE action, the one definition every part uses: Δxyz (3) and Δaxis-angle (3) in
// [−1, 1], gripper −1 open / +1 close.
inline constexpr int kActionDim = 7;
using Action = std::array<double, kActionDim>;
// What one unit of action moves the hand by in one control step (robosuite's OSC_POSE scaling as
// our arm uses it): 5 cm of translation, 0.5 rad of rotation.
inline constexpr double kActionMetresPerUnit = 0.05, kActionRadiansPerUnit = 0.5;

struct DemoGrasp {  // target-domain affordance ground truth at one grasp
  uint32_t frame = 0;
  std::array<double, 3> contact{};
  std::array<float, 2> uv{};
  uint8_t valid = 0;  // the contact projects in front of the camera and inside the image
  std::array<double, 7> object_pose{0, 0, 0, 1, 0, 0, 0};
};

struct Demo {
  int64_t steps = 0;            // T
  std::vector<double> actions;  // T × 7
  std::vector<double> rewards;  // T
  std::vector<int64_t> dones;   // T
  std::vector<double> states;   // T × state_dim
  int64_t state_dim = 0;
  int64_t image_size = 0;                // H = W; 0 when images were not read or not recorded
  std::vector<uint8_t> agentview_rgb;    // T × H × W × 3
  std::vector<uint8_t> eye_in_hand_rgb;  // T × H × W × 3
  std::vector<double> ee_pos, ee_ori;    // T × 3 each
  std::vector<double> gripper_states;    // T × 2
  std::vector<double> joint_states;      // T × joints
  int64_t joints = 7;
  std::vector<DemoGrasp> grasps;
  // Evaluation truth from the renderer's id mask (T × objects × 3: u, v ∈ [0, 1], pixels), for the
  // nearest-object-centroid baseline; empty (objects 0) in files recorded without it.
  std::vector<float> object_centroids;
  int64_t centroid_objects = 0;
  std::string camera = "agentview";  // the camera `grasps[].uv` is in
  int64_t seed = -1;                 // the task instance's seed (attr `seed`), so a replay starts where it did
};

struct DemosFile {
  std::string env_args;      // JSON
  std::string problem_info;  // JSON (LIBERO's data.attrs: language_instruction, …); "" when absent
  std::vector<Demo> demos;
};

// The layout version g2p writes (data.attrs g2p_format). Files without it — g2p's from before it
// existed, or robomimic's and LIBERO's own — are read as they are.
inline constexpr const char* kDemosFormat = "g2p.demos/2";

// What a written file carries for robomimic's and LIBERO's loaders (docs/formats.md).
struct DemosOptions {
  bool next_obs = true;         // data/demo_<i>/next_obs/, which robomimic reads by default
  double valid_fraction = 0.1;  // of the demos named in mask/valid (robomimic's filter keys), the rest in mask/train
};

void ValidateDemo(const Demo& d, const std::string& where);
void WriteDemos(const std::string& path, const DemosFile& f, const DemosOptions& options = {});

// Writes a demos file one demo at a time into PATH.partial, so memory stays flat in the number of
// demos and a killed run keeps what it had committed: constructed again on the same PATH (and the
// same env_args) it resumes after the last Commit. Finish() writes the total and renames the file
// to PATH. The result holds the same demos as one WriteDemos (its bytes may differ after a resume:
// HDF5 keeps the space of the dropped groups).
class DemosWriter {
 public:
  DemosWriter(std::string path, std::string env_args, DemosOptions options = {});
  ~DemosWriter();                                   // leaves PATH.partial for a resume unless Finish or Abandon ran
  int64_t demos() const { return count_; }          // committed (resumed ones included)
  int64_t attempts() const { return attempts_; }    // the caller's progress as of the last Commit
  int64_t pending() const { return uncommitted_; }  // appended since the last Commit
  void Append(const Demo& d);                       // validated, written and flushed now
  void Commit(int64_t attempts);                    // what a resume keeps: the demos so far
  int64_t Finish();                                 // returns the total samples
  void Abandon();                                   // removes the partial file

 private:
  bool Resume();
  std::string path_, partial_, env_args_;
  DemosOptions options_;
  std::unique_ptr<h5::Handle> file_;
  int64_t count_ = 0, uncommitted_ = 0, attempts_ = 0, samples_ = 0, pending_samples_ = 0;
};
// images = false skips the two image datasets (analysis needs only the low-dimensional streams).
// Reads g2p's files and robomimic's and LIBERO's published layout alike: integer rewards and
// dones converted, frames stored bottom-up (macros_image_convention "opengl") turned top row first.
DemosFile ReadDemos(const std::string& path, bool images = true);

}  // namespace g2p
