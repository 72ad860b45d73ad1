// g2p.recording/1: round trip, atomic writes, and refusal of malformed files with messages
// naming the file, the dataset and the first bad frame.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>

#include "core/data/io/hdf5_util.h"
#include "core/util/check.h"
#include "tests/testing/recordings.h"

namespace g2p {
namespace {

namespace fs = std::filesystem;

class RecordingFile : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("g2p_rec_" + std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string Path(const std::string& name) const { return (dir_ / name).string(); }

  // Writes a valid recording, then lets `edit` damage it through HDF5 directly.
  std::string Damaged(const std::function<void(const h5::Location&)>& edit) {
    const std::string p = Path("bad.h5");
    WriteRecording(p, testing::SmallRecording());
    h5::Handle f(H5Fopen(p.c_str(), H5F_ACC_RDWR, H5P_DEFAULT), H5Fclose);
    edit({f.get(), p});
    return p;
  }
  static std::string ErrorOf(const std::string& path) {
    try {
      ReadRecording(path);
    } catch (const Error& e) {
      return e.what();
    }
    return "";
  }
  fs::path dir_;
};

TEST_F(RecordingFile, RoundTripKeepsEveryField) {
  const Recording r = testing::SmallRecording();
  WriteRecording(Path("r.h5"), r);
  const Recording q = ReadRecording(Path("r.h5"));
  EXPECT_EQ(q.player, "p00");
  EXPECT_EQ(q.seed, 7);
  EXPECT_EQ(q.time, r.time);
  EXPECT_EQ(q.K, r.K);
  EXPECT_EQ(q.width, 224);
  EXPECT_EQ(q.T_wc, r.T_wc);
  EXPECT_EQ(q.left.joints, r.left.joints);
  EXPECT_EQ(q.right.tracked, r.right.tracked);
  EXPECT_EQ(q.right.true_palm, r.right.true_palm);
  EXPECT_EQ(q.object_names, r.object_names);
  EXPECT_EQ(q.object_poses, r.object_poses);
  EXPECT_EQ(q.capacity_ml, r.capacity_ml);
  ASSERT_EQ(q.fill.size(), r.fill.size());
  EXPECT_TRUE(std::isnan(q.fill[1]));
  EXPECT_EQ(q.fill[2], r.fill[2]);
  ASSERT_EQ(q.events.size(), 2u);
  EXPECT_EQ(q.events[1].frame, 8u);
  EXPECT_EQ(q.events[1].kind, 1);
  ASSERT_EQ(q.done.size(), 3u);
  EXPECT_EQ(q.done[2].predicate, 2);
  EXPECT_EQ(q.subtask, r.subtask);
  ASSERT_EQ(q.true_contacts.size(), 1u);
  EXPECT_EQ(q.true_contacts[0].point[2], 0.93);
  ASSERT_EQ(q.game.size(), 2u);
  EXPECT_EQ(q.game[0].zh, "把番茄放进锅里。");  // UTF-8 through HDF5
  EXPECT_EQ(q.game[1].kind, GameEvent::kFeedback);
  for (const auto& e : fs::directory_iterator(dir_)) EXPECT_EQ(e.path().filename(), "r.h5");  // no temp left
}

TEST_F(RecordingFile, InvalidRecordingIsNotWrittenAndOldFileSurvives) {
  WriteRecording(Path("r.h5"), testing::SmallRecording());
  Recording bad = testing::SmallRecording();
  bad.time[5] = bad.time[4];
  try {
    WriteRecording(Path("r.h5"), bad);
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("/time: not increasing (first bad frame 5)"), std::string::npos) << e.what();
  }
  EXPECT_EQ(ReadRecording(Path("r.h5")).time, testing::SmallRecording().time);
}

TEST_F(RecordingFile, DropoutsAreValidButNaNInTrackedFramesIsNot) {
  Recording r = testing::SmallRecording();
  r.left.tracked[3] = 0;
  r.left.joints[(3 * kHandJoints + 4) * 7] = NAN;  // an untracked frame may hold anything
  EXPECT_NO_THROW(WriteRecording(Path("dropout.h5"), r));
  r.left.tracked[3] = 1;
  try {
    WriteRecording(Path("nan.h5"), r);
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find(
                  "/hands/left/joints: joint 4 is not finite with a unit quaternion (first bad frame 3)"),
              std::string::npos)
        << e.what();
  }
  EXPECT_FALSE(fs::exists(Path("nan.h5")));
}

TEST_F(RecordingFile, MissingDatasetIsNamed) {
  const std::string p = Damaged([](const h5::Location& l) { H5Ldelete(l.id, "/objects/poses", H5P_DEFAULT); });
  const std::string e = ErrorOf(p);
  EXPECT_NE(e.find(p + ": /objects/poses: missing dataset"), std::string::npos) << e;
}

TEST_F(RecordingFile, WrongJointCountNamesTheShape) {
  const std::string p = Damaged([](const h5::Location& l) {
    H5Ldelete(l.id, "/hands/left/joints", H5P_DEFAULT);
    const std::vector<float> joints(12 * 24 * 7, 0.0f);
    h5::Write(l, "/hands/left/joints", {12, 24, 7}, joints.data());
  });
  const std::string e = ErrorOf(p);
  EXPECT_NE(e.find("/hands/left/joints: has shape (12,24,7), expected (T,26,7)"), std::string::npos) << e;
}

TEST_F(RecordingFile, NonIncreasingTimeAndNaNPosesNameTheFirstBadFrame) {
  std::string p = Damaged([](const h5::Location& l) {
    std::vector<double> t = h5::Read<double>(l, "/time");
    t[7] = t[6];
    h5::Handle d(H5Dopen2(l.id, "/time", H5P_DEFAULT), H5Dclose);
    H5Dwrite(d.get(), H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, t.data());
  });
  EXPECT_NE(ErrorOf(p).find("/time: not increasing (first bad frame 7)"), std::string::npos) << ErrorOf(p);
  p = Damaged([](const h5::Location& l) {
    std::vector<float> poses = h5::Read<float>(l, "/objects/poses");
    poses[(9 * 2 + 1) * 7 + 2] = NAN;  // frame 9, object 1, z
    h5::Handle d(H5Dopen2(l.id, "/objects/poses", H5P_DEFAULT), H5Dclose);
    H5Dwrite(d.get(), H5T_NATIVE_FLOAT, H5S_ALL, H5S_ALL, H5P_DEFAULT, poses.data());
  });
  EXPECT_NE(ErrorOf(p).find("/objects/poses: object 1 is not finite with a unit quaternion (first bad frame 9)"),
            std::string::npos)
      << ErrorOf(p);
}

TEST_F(RecordingFile, TruncatedOrForeignFilesAreRefused) {
  WriteRecording(Path("r.h5"), testing::SmallRecording());
  const auto size = fs::file_size(Path("r.h5"));
  fs::copy_file(Path("r.h5"), Path("cut.h5"));
  fs::resize_file(Path("cut.h5"), size / 3);
  EXPECT_NE(ErrorOf(Path("cut.h5")).find(Path("cut.h5")), std::string::npos);
  EXPECT_FALSE(ErrorOf(Path("cut.h5")).empty());
  std::ofstream(Path("text.h5")) << "not hdf5";
  EXPECT_NE(ErrorOf(Path("text.h5")).find("not an HDF5 file"), std::string::npos);
  const std::string p =
      Damaged([](const h5::Location& l) { h5::WriteAttribute(l, "/", "schema", std::string("other/2")); });
  EXPECT_NE(ErrorOf(p).find("'other/2', expected 'g2p.recording/1'"), std::string::npos) << ErrorOf(p);
}

// An independent reader (h5py) validates a written file against the schema.
TEST_F(RecordingFile, IndependentH5pyReaderAcceptsIt) {
  if (std::system("/usr/bin/python3 -c 'import h5py, numpy' 2>/dev/null") != 0)
    GTEST_SKIP() << "python3-h5py not installed (scripts/setup.sh installs it)";
  WriteRecording(Path("r.h5"), testing::SmallRecording());
  const std::string cmd = "/usr/bin/python3 " G2P_SOURCE_DIR "/tests/reference/check_recording.py " + Path("r.h5");
  EXPECT_EQ(std::system(cmd.c_str()), 0) << cmd;
}

}  // namespace
}  // namespace g2p
