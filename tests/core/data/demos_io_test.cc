// The robomimic-layout demos file: round trip, the layout other readers expect, and bad input.
#include <gtest/gtest.h>
#include <hdf5.h>

#include <filesystem>
#include <fstream>

#include "core/data/io/demos.h"
#include "core/data/io/hdf5_util.h"
#include "tests/testing/demos.h"

#include "tests/testing/errors.h"

namespace g2p {
namespace {

namespace fs = std::filesystem;

std::string TempPath(const std::string& name) {
  return (fs::temp_directory_path() / ("g2p_demos_" + std::to_string(::getpid()) + "_" + name)).string();
}

using testing::ErrorOf;

TEST(Demos, RoundTripKeepsEveryStreamAndTheAffordanceTruth) {
  const DemosFile f = testing::SmallDemos();
  const std::string path = TempPath("rt.h5");
  WriteDemos(path, f);
  const DemosFile g = ReadDemos(path);
  ASSERT_EQ(g.demos.size(), 2u);
  EXPECT_EQ(g.env_args, f.env_args);
  for (size_t i = 0; i < 2; ++i) {
    const Demo &a = f.demos[i], &b = g.demos[i];
    EXPECT_EQ(b.steps, a.steps);
    EXPECT_EQ(b.actions, a.actions);
    EXPECT_EQ(b.rewards, a.rewards);
    EXPECT_EQ(b.dones, a.dones);
    EXPECT_EQ(b.states, a.states);
    EXPECT_EQ(b.state_dim, a.state_dim);
    EXPECT_EQ(b.agentview_rgb, a.agentview_rgb);
    EXPECT_EQ(b.eye_in_hand_rgb, a.eye_in_hand_rgb);
    EXPECT_EQ(b.ee_pos, a.ee_pos);
    EXPECT_EQ(b.ee_ori, a.ee_ori);
    EXPECT_EQ(b.gripper_states, a.gripper_states);
    EXPECT_EQ(b.joint_states, a.joint_states);
    ASSERT_EQ(b.grasps.size(), 1u);
    EXPECT_EQ(b.grasps[0].frame, a.grasps[0].frame);
    EXPECT_EQ(b.grasps[0].contact, a.grasps[0].contact);
    EXPECT_EQ(b.grasps[0].uv, a.grasps[0].uv);
    EXPECT_EQ(b.grasps[0].object_pose, a.grasps[0].object_pose);
    EXPECT_EQ(b.camera, "agentview");
    EXPECT_EQ(b.centroid_objects, 2);
    EXPECT_EQ(b.object_centroids, a.object_centroids);
  }
  const DemosFile no_images = ReadDemos(path, false);
  EXPECT_TRUE(no_images.demos[0].agentview_rgb.empty());
  EXPECT_EQ(no_images.demos[0].object_centroids, f.demos[0].object_centroids) << "evaluation truth without images";
  fs::remove(path);
}

TEST(Demos, LayoutIsRobomimics) {
  const std::string path = TempPath("layout.h5");
  WriteDemos(path, testing::SmallDemos(3, 10, 4));
  h5::Handle file = h5::OpenFile(path);
  const h5::Location loc{file.get(), path};
  EXPECT_EQ(h5::ReadNumberAttribute(loc, "/data", "total"), 30);
  EXPECT_EQ(h5::ReadNumberAttribute(loc, "/data/demo_2", "num_samples"), 10);
  EXPECT_EQ(h5::Dims(loc, "/data/demo_0/actions"), (Shape{10, 7}));
  EXPECT_EQ(h5::Dims(loc, "/data/demo_0/obs/agentview_rgb"), (Shape{10, 4, 4, 3}));
  EXPECT_EQ(h5::Dims(loc, "/data/demo_1/obs/joint_states"), (Shape{10, 7}));
  EXPECT_TRUE(h5::Exists(loc, "/data/demo_1/affordance/uv"));
  fs::remove(path);
}

TEST(Demos, ActionsOutsideTheUnitBoxAreRefusedBeforeAnythingIsWritten) {
  const std::string path = TempPath("bad_action.h5");
  WriteDemos(path, testing::SmallDemos(1));
  DemosFile f = testing::SmallDemos(2);
  f.demos[1].actions[3 * 7 + 2] = 1.5;
  const std::string e = ErrorOf([&] { WriteDemos(path, f); });
  EXPECT_NE(e.find("demo_1/actions"), std::string::npos) << e;
  EXPECT_NE(e.find("step 3"), std::string::npos) << e;
  EXPECT_EQ(ReadDemos(path).demos.size(), 1u);  // the previous file is intact
  fs::remove(path);
}

// Edits one dataset of a valid file in place with the HDF5 C API.
void Mutate(const std::string& path, const std::function<void(hid_t)>& edit) {
  const hid_t f = H5Fopen(path.c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
  ASSERT_GE(f, 0);
  edit(f);
  H5Fclose(f);
}

TEST(Demos, MalformedFilesNameTheFileAndTheDataset) {
  struct Case {
    std::string name, expect;
    std::function<void(hid_t)> edit;
  };
  const std::vector<Case> cases = {
      {"missing_obs", "demo_0/obs/ee_pos",
       [](hid_t f) {
         H5Ldelete(f, "/data/demo_0/obs/ee_pos", H5P_DEFAULT);
       }},
      {"num_samples", "num_samples",
       [](hid_t f) {
         const hid_t g = H5Gopen2(f, "/data/demo_1", H5P_DEFAULT);
         H5Adelete(g, "num_samples");
         H5Gclose(g);
       }},
      {"short_rewards", "demo_0/rewards",
       [](hid_t f) {
         H5Ldelete(f, "/data/demo_0/rewards", H5P_DEFAULT);
         const hsize_t n = 3;
         const hid_t s = H5Screate_simple(1, &n, nullptr);
         const hid_t d =
             H5Dcreate2(f, "/data/demo_0/rewards", H5T_NATIVE_DOUBLE, s, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
         const double v[3] = {0, 0, 1};
         H5Dwrite(d, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, v);
         H5Dclose(d);
         H5Sclose(s);
       }},
      {"centroid_shape", "demo_1/affordance/object_centroids",
       [](hid_t f) {
         H5Ldelete(f, "/data/demo_1/affordance/object_centroids", H5P_DEFAULT);
         const hsize_t n[2] = {20, 6};
         const hid_t s = H5Screate_simple(2, n, nullptr);
         const hid_t d = H5Dcreate2(f, "/data/demo_1/affordance/object_centroids", H5T_NATIVE_FLOAT, s, H5P_DEFAULT,
                                    H5P_DEFAULT, H5P_DEFAULT);
         const std::vector<float> v(120, 0.0f);
         H5Dwrite(d, H5T_NATIVE_FLOAT, H5S_ALL, H5S_ALL, H5P_DEFAULT, v.data());
         H5Dclose(d);
         H5Sclose(s);
       }},
      {"centroid_range", "expected u, v in [0, 1]",
       [](hid_t f) {
         const hid_t d = H5Dopen2(f, "/data/demo_0/affordance/object_centroids", H5P_DEFAULT);
         std::vector<float> v(20 * 2 * 3);
         H5Dread(d, H5T_NATIVE_FLOAT, H5S_ALL, H5S_ALL, H5P_DEFAULT, v.data());
         v[3 * 2 * 7] = 1.5f;  // step 7, object 0: u beyond the image
         H5Dwrite(d, H5T_NATIVE_FLOAT, H5S_ALL, H5S_ALL, H5P_DEFAULT, v.data());
         H5Dclose(d);
       }},
      {"total", "attribute total",
       [](hid_t f) {
         const hid_t g = H5Gopen2(f, "/data", H5P_DEFAULT);
         H5Adelete(g, "total");
         const hid_t s = H5Screate(H5S_SCALAR);
         const hid_t a = H5Acreate2(g, "total", H5T_NATIVE_INT64, s, H5P_DEFAULT, H5P_DEFAULT);
         const int64_t v = 999;
         H5Awrite(a, H5T_NATIVE_INT64, &v);
         H5Aclose(a);
         H5Sclose(s);
         H5Gclose(g);
       }},
  };
  for (const Case& c : cases) {
    const std::string path = TempPath(c.name + ".h5");
    WriteDemos(path, testing::SmallDemos(2, 20, 4));
    Mutate(path, c.edit);
    const std::string e = ErrorOf([&] { ReadDemos(path); });
    EXPECT_NE(e.find(path), std::string::npos) << c.name << ": " << e;
    EXPECT_NE(e.find(c.expect), std::string::npos) << c.name << ": " << e;
    fs::remove(path);
  }
}

TEST(Demos, TruncatedAndForeignFilesAreRefused) {
  const std::string path = TempPath("trunc.h5");
  WriteDemos(path, testing::SmallDemos(2, 20, 8));
  fs::resize_file(path, fs::file_size(path) / 2);
  EXPECT_NE(ErrorOf([&] { ReadDemos(path); }).find(path), std::string::npos);
  std::ofstream(path, std::ios::trunc) << "not hdf5";
  EXPECT_NE(ErrorOf([&] { ReadDemos(path); }).find(path), std::string::npos);
  fs::remove(path);
}

// The incremental writer: the same demos as WriteDemos; a writer dropped mid-run (as by a kill)
// leaves a partial file that the next writer resumes after its last commit.
void ExpectSameDemos(const DemosFile& a, const DemosFile& b) {
  ASSERT_EQ(a.demos.size(), b.demos.size());
  EXPECT_EQ(a.env_args, b.env_args);
  for (size_t i = 0; i < a.demos.size(); ++i) {
    EXPECT_EQ(a.demos[i].actions, b.demos[i].actions) << i;
    EXPECT_EQ(a.demos[i].agentview_rgb, b.demos[i].agentview_rgb) << i;
    EXPECT_EQ(a.demos[i].seed, b.demos[i].seed) << i;
  }
}

TEST(DemosWriter, WritesWhatWriteDemosWrites) {
  const DemosFile f = testing::SmallDemos(3, 10, 4);
  const std::string whole = TempPath("whole.h5"), step = TempPath("step.h5");
  WriteDemos(whole, f);
  DemosWriter w(step, f.env_args);
  for (const Demo& d : f.demos) w.Append(d);
  w.Commit(3);
  EXPECT_EQ(w.Finish(), 30);
  ExpectSameDemos(ReadDemos(whole), ReadDemos(step));
  EXPECT_FALSE(fs::exists(step + ".partial"));
  h5::Handle file = h5::OpenFile(step);
  EXPECT_FALSE(h5::HasAttribute({file.get(), step}, "/data", "g2p.attempts"));  // no bookkeeping left
  fs::remove(whole);
  fs::remove(step);
}

TEST(DemosWriter, ResumesAfterItsLastCommitAndDropsTheRest) {
  const DemosFile f = testing::SmallDemos(3, 10, 4);
  const std::string path = TempPath("resume.h5");
  {
    DemosWriter w(path, f.env_args);
    w.Append(f.demos[0]);
    w.Append(f.demos[1]);
    w.Commit(16);
    w.Append(f.demos[2]);  // not committed: the run dies here
  }
  EXPECT_FALSE(fs::exists(path));
  ASSERT_TRUE(fs::exists(path + ".partial"));
  DemosWriter again(path, f.env_args);
  EXPECT_EQ(again.demos(), 2);
  EXPECT_EQ(again.attempts(), 16);
  again.Append(f.demos[2]);
  again.Commit(24);
  EXPECT_EQ(again.Finish(), 30);
  ExpectSameDemos(ReadDemos(path), f);
  fs::remove(path);
}

TEST(DemosWriter, RefusesAnotherRunsPartialFileAndStartsOverADamagedOne) {
  const DemosFile f = testing::SmallDemos(2, 10, 4);
  const std::string path = TempPath("other.h5");
  {
    DemosWriter w(path, f.env_args);
    w.Append(f.demos[0]);
    w.Commit(8);
  }
  const std::string e = ErrorOf([&] { DemosWriter w(path, "{\"task\": \"another\"}"); });
  EXPECT_NE(e.find(path + ".partial: a killed run's demos of another task or seed"), std::string::npos) << e;
  fs::resize_file(path + ".partial", 100);  // what a kill inside HDF5's metadata write can leave
  DemosWriter fresh(path, f.env_args);
  EXPECT_EQ(fresh.demos(), 0);
  EXPECT_EQ(fresh.attempts(), 0);
  fresh.Abandon();
  EXPECT_FALSE(fs::exists(path + ".partial"));
}

}  // namespace
}  // namespace g2p

namespace g2p {
namespace {

// What robomimic's and LIBERO's loaders read beyond the demos: next_obs one step on (the last row
// repeated), ee_states, the filter keys as a split of every demo, and the file attributes.
TEST(Demos, CarriesNextObsMasksAndTheLoadersAttributes) {
  const DemosFile f = testing::SmallDemos(10, 6, 4);
  const std::string path = TempPath("layout.h5");
  WriteDemos(path, f);
  h5::Handle file = h5::OpenFile(path);
  const h5::Location loc{file.get(), path};
  const Demo& d = f.demos[3];
  const std::vector<double> next = h5::Read<double>(loc, "/data/demo_3/next_obs/ee_pos");
  for (int64_t t = 0; t < d.steps; ++t)
    for (int k = 0; k < 3; ++k) EXPECT_EQ(next[3 * t + k], d.ee_pos[3 * std::min(t + 1, d.steps - 1) + k]) << t;
  const std::vector<uint8_t> next_rgb = h5::Read<uint8_t>(loc, "/data/demo_3/next_obs/agentview_rgb");
  EXPECT_TRUE(std::equal(next_rgb.begin(), next_rgb.begin() + 48, d.agentview_rgb.begin() + 48));
  const std::vector<double> ee = h5::Read<double>(loc, "/data/demo_3/obs/ee_states");
  EXPECT_EQ(std::vector<double>(ee.begin(), ee.begin() + 6),
            (std::vector<double>{d.ee_pos[0], d.ee_pos[1], d.ee_pos[2], d.ee_ori[0], d.ee_ori[1], d.ee_ori[2]}));
  std::vector<std::string> train = h5::ReadStrings(loc, "/mask/train"), valid = h5::ReadStrings(loc, "/mask/valid");
  EXPECT_EQ(valid.size(), 1u) << "10 % of 10 demos";
  train.insert(train.end(), valid.begin(), valid.end());
  std::sort(train.begin(), train.end());
  std::vector<std::string> all;
  for (int i = 0; i < 10; ++i) all.push_back("demo_" + std::to_string(i));
  std::sort(all.begin(), all.end());
  EXPECT_EQ(train, all) << "every demo in exactly one of the two";
  EXPECT_EQ(h5::ReadStringAttribute(loc, "/data", "g2p_format"), kDemosFormat);
  EXPECT_EQ(h5::ReadStringAttribute(loc, "/data", "macros_image_convention"), "opencv");
  EXPECT_EQ(h5::ReadNumberAttribute(loc, "/data", "num_demos"), 10);
  EXPECT_NE(h5::ReadStringAttribute(loc, "/data", "problem_info").find("\"problem_name\":\"bowl_on_plate\""),
            std::string::npos);
  file = h5::Handle();
  WriteDemos(path, f, {.next_obs = false, .valid_fraction = 0.1});
  file = h5::OpenFile(path);
  EXPECT_FALSE(h5::Exists(h5::Location{file.get(), path}, "/data/demo_0/next_obs"));
  file = h5::Handle();
  fs::remove(path);
}

// A file declaring robosuite's "opengl" convention stores each frame bottom-up; reading turns it
// top row first. A layout version g2p does not know is refused, naming what it expected.
TEST(Demos, ReadsBottomUpFramesTopRowFirstAndRefusesAnUnknownVersion) {
  const DemosFile f = testing::SmallDemos(1, 3, 4);
  const std::string path = TempPath("opengl.h5");
  WriteDemos(path, f);
  {
    h5::Handle file = h5::OpenFileForUpdate(path);
    h5::WriteAttribute(h5::Location{file.get(), path}, "/data", "macros_image_convention", std::string("opengl"));
  }
  const Demo& a = f.demos[0];
  const Demo b = ReadDemos(path).demos[0];
  const int64_t row = 4 * 3, frame = 4 * row;
  for (int64_t t = 0; t < a.steps; ++t)
    for (int64_t r = 0; r < 4; ++r)
      EXPECT_TRUE(std::equal(b.agentview_rgb.begin() + t * frame + r * row,
                             b.agentview_rgb.begin() + t * frame + (r + 1) * row,
                             a.agentview_rgb.begin() + t * frame + (3 - r) * row))
          << "frame " << t << " row " << r;
  {
    h5::Handle file = h5::OpenFileForUpdate(path);
    h5::WriteAttribute(h5::Location{file.get(), path}, "/data", "g2p_format", std::string("g2p.demos/9"));
  }
  EXPECT_EQ(ErrorOf([&] { ReadDemos(path); }),
            path + ": /data: attribute g2p_format is 'g2p.demos/9', expected 'g2p.demos/2' (a newer g2p wrote it)");
  fs::remove(path);
}

}  // namespace
}  // namespace g2p
