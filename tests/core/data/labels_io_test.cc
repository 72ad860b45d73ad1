// The g2p.labels/1 file: round trip (with each recording's identity) and bad input.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>

#include "core/data/gameplay/affordance_labels.h"
#include "core/data/io/hdf5_util.h"
#include "tests/testing/errors.h"
#include "tests/testing/labels.h"

namespace g2p {
namespace {

namespace fs = std::filesystem;
using testing::ErrorOf;

std::string TempPath(const std::string& name) {
  return (fs::temp_directory_path() / ("g2p_labels_" + std::to_string(::getpid()) + "_" + name)).string();
}

using testing::SmallLabels;

TEST(Labels, RoundTripKeepsEveryFieldAndTheRecordingsIdentity) {
  const Labels a = SmallLabels();
  const std::string path = TempPath("rt.h5");
  WriteLabels(path, a);
  const Labels b = ReadLabels(path);
  EXPECT_EQ(b.recordings, a.recordings);
  ASSERT_EQ(b.sources.size(), 2u);
  for (size_t i = 0; i < 2; ++i) {
    EXPECT_EQ(b.sources[i].content, a.sources[i].content);
    EXPECT_EQ(b.sources[i].frames, a.sources[i].frames);
    EXPECT_EQ(b.sources[i].seed, a.sources[i].seed);
  }
  ASSERT_EQ(b.grasps.size(), 1u);
  EXPECT_EQ(b.grasps[0].t_r_kp, 70u);
  EXPECT_EQ(b.grasps[0].subgoal, a.grasps[0].subgoal);
  ASSERT_EQ(b.frames.size(), 2u);
  EXPECT_EQ(b.frames[1].frame, 60u);
  EXPECT_FLOAT_EQ(b.frames[0].v, 70.25f);
  fs::remove(path);
}

// Damages one dataset of a valid file and returns the reader's error.
template <typename Damage>
std::string ErrorAfter(const Damage& damage) {
  const std::string path = TempPath("bad.h5");
  WriteLabels(path, SmallLabels());
  {
    h5::Handle f = h5::OpenFileForUpdate(path);
    damage(h5::Location{f.get(), path});
  }
  const std::string e = ErrorOf([&] { ReadLabels(path); });
  fs::remove(path);
  return e;
}

TEST(Labels, RefusesFramesBeyondTheirRecordingNaNAndHalfAnIdentity) {
  std::string e = ErrorAfter([](const h5::Location& loc) {
    const uint32_t frames[] = {40, 250};  // recording 1 has 200 frames
    h5::Delete(loc, "/frames/frame");
    h5::Write(loc, "/frames/frame", {2}, frames);
  });
  EXPECT_NE(e.find("/frames/frame: row 1 is frame 250 of recording 1, which has 200 frames"), std::string::npos) << e;
  e = ErrorAfter([](const h5::Location& loc) {
    const float uv[] = {NAN, 1, 2, 3};
    h5::Delete(loc, "/frames/uv");
    h5::Write(loc, "/frames/uv", {2, 2}, uv);
  });
  EXPECT_NE(e.find("/frames/uv: row 0 holds nan"), std::string::npos) << e;
  e = ErrorAfter([](const h5::Location& loc) { h5::Delete(loc, "/recordings_seed"); });
  EXPECT_NE(e.find("/recordings_seed"), std::string::npos) << e;
  e = ErrorAfter([](const h5::Location& loc) {
    const uint32_t rec[] = {1, 2};  // two recordings: index 2 names none
    h5::Delete(loc, "/frames/recording");
    h5::Write(loc, "/frames/recording", {2}, rec);
  });
  EXPECT_NE(e.find("/frames/recording: row 1 names recording 2 of 2"), std::string::npos) << e;
}

// The image and heatmap sizes divide the contacts: whole and positive, or refused (a huge or NaN
// size would also overflow the integer it is read into).
TEST(Labels, RefusesSizesThatAreNotWholePositivePixelCounts) {
  for (const double bad : {0.0, -128.0, 12.5, 1e300, std::nan("")}) {
    const std::string e =
        ErrorAfter([&](const h5::Location& loc) { h5::WriteAttribute(loc, "/", "image_width", bad); });
    EXPECT_NE(e.find("/ (attr image_width): "), std::string::npos) << bad << ": " << e;
    EXPECT_NE(e.find("expected a whole number of pixels in [1, 1048576]"), std::string::npos) << e;
  }
  std::string e = ErrorAfter([](const h5::Location& loc) { h5::WriteAttribute(loc, "/", "heatmap", 0.0); });
  EXPECT_NE(e.find("/ (attr heatmap): 0"), std::string::npos) << e;
  e = ErrorAfter([](const h5::Location& loc) { h5::WriteAttribute(loc, "/", "H_r_s", -1.0); });
  EXPECT_NE(e.find("/ (attr H_r_s): -1, expected a finite lookback"), std::string::npos) << e;
}

TEST(Labels, FilesWithoutTheIdentityStillRead) {  // written by a g2p before it was recorded
  Labels a = SmallLabels();
  a.sources.clear();
  const std::string path = TempPath("old.h5");
  WriteLabels(path, a);
  EXPECT_TRUE(ReadLabels(path).sources.empty());
  fs::remove(path);
}

}  // namespace
}  // namespace g2p
