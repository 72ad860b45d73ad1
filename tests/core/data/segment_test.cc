// Gameplay-driven segmentation on a hand-built recording whose segments are known.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "core/data/gameplay/segment.h"
#include "tests/testing/recordings.h"

namespace g2p {
namespace {

Recording TwoRecipes() {
  Recording r = testing::SmallRecording(12);
  r.recipe = "soup,tea";
  // soup: subtasks 0 (frames 0–3) and 1 (4–7); tea: subtask 0 (8–11).
  r.subtask = {0, 0, 0, 0, 1, 1, 1, 1, 0, 0, 0, 0};
  r.game = {{0, GameEvent::kPrompt, "Put the tomato in the pot.", "把番茄放进锅里。"},
            {4, GameEvent::kPrompt, "Pour 400 ml.", "倒400毫升。"},
            {7, GameEvent::kFeedback, "Well done!", "做得好！"},
            {8, GameEvent::kPrompt, "Put the cup on the plate.", "把杯子放到盘子上。"}};
  r.done = {{0, 3, 0, 1}, {1, 7, 2, 0}, {0, 10, 0, 1}};
  r.events = {{1, 1, 0, 0}, {3, 1, 0, 1}, {9, 0, 1, 0}};
  return r;
}

TEST(Segment, CutsAtPromptsAndLabelsFromPredicatesAndEvents) {
  const auto segments = SegmentRecording(TwoRecipes(), [](const std::string& recipe, int k) {
    return recipe == "soup" && k == 1 ? std::string("pour") : std::string("pick_place");
  });
  ASSERT_EQ(segments.size(), 3u);
  EXPECT_EQ(segments[0].start, 0u);
  EXPECT_EQ(segments[0].end, 3u);
  EXPECT_EQ(segments[0].recipe, "soup");
  EXPECT_TRUE(segments[0].success);
  EXPECT_EQ(segments[0].anchors.size(), 2u);  // grasp at 1, release at 3
  EXPECT_EQ(segments[1].primitive, "pour");
  EXPECT_EQ(segments[1].predicate, 2);
  EXPECT_FALSE(segments[1].success);
  EXPECT_TRUE(segments[1].anchors.empty());
  EXPECT_EQ(segments[2].recipe, "tea");  // numbering restarted: the next recipe
  EXPECT_EQ(segments[2].start, 8u);
  EXPECT_EQ(segments[2].end, 11u);
  EXPECT_EQ(segments[2].success_frame, 10u);
  ASSERT_EQ(segments[2].anchors.size(), 1u);
  EXPECT_EQ(segments[2].anchors[0].hand, 0);
}

TEST(Segment, CsvQuotesTextAndKeepsUtf8) {
  const std::string path = (std::filesystem::temp_directory_path() / "g2p_segments_test.csv").string();
  auto segments = SegmentRecording(TwoRecipes(), [](const std::string&, int) { return std::string("pick_place"); });
  segments[0].prompt_en = "Say \"hi\", then go";
  WriteSegmentsCsv(path, "rec.h5", segments);
  std::ifstream in(path);
  std::string header, row;
  std::getline(in, header);
  std::getline(in, row);
  EXPECT_EQ(header.substr(0, 34), "recording,segment,start_frame,end_");
  EXPECT_NE(row.find("\"Say \"\"hi\"\", then go\""), std::string::npos) << row;
  EXPECT_NE(row.find("把番茄放进锅里。"), std::string::npos);
  EXPECT_NE(row.find("\"g:1:1:0;r:3:1:0\""), std::string::npos) << row;
  std::filesystem::remove(path);
}

}  // namespace
}  // namespace g2p
