// What a backbone computes from: the image kinds give Features and hold no rows; the npy kind holds
// rows (in the feature cache's frame order), gives each by index, and refuses images and rows it
// does not have, naming its file.
#include <gtest/gtest.h>

#include <unistd.h>

#include <filesystem>
#include <functional>
#include <string>

#include "core/data/backbone/backbone.h"
#include "core/io/npy.h"
#include "core/util/check.h"

namespace g2p {
namespace {

namespace fs = std::filesystem;

std::string MessageOf(const std::function<void()>& f) {
  try {
    f();
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

TEST(BackboneInput, ImageBackbonesHoldNoRows) {
  const auto embedded = MakeBackbone("embedded");
  EXPECT_EQ(embedded->input(), Backbone::Input::kImages);
  EXPECT_EQ(embedded->rows(), 0);
  EXPECT_NE(MessageOf([&] { embedded->Row(0); }).find("embedded: computes features from images"), std::string::npos);
}

TEST(BackboneInput, AnNpyBackboneGivesItsRowsByIndexAndNoImageFeatures) {
  const fs::path path = fs::temp_directory_path() / ("g2p_rows_" + std::to_string(::getpid()) + ".npy");
  Tensor features = Tensor::Empty({3, 2, kFeatureGrid, kFeatureGrid});
  for (int64_t i = 0; i < features.numel(); ++i) features.data()[i] = static_cast<float>(i);
  SaveNpy(path.string(), features);
  const auto npy = MakeBackbone("npy:" + path.string());
  EXPECT_EQ(npy->input(), Backbone::Input::kRows);
  EXPECT_EQ(npy->rows(), 3);
  EXPECT_EQ(npy->channels(), 2);
  const int64_t per = 2 * kFeatureGrid * kFeatureGrid;
  EXPECT_EQ(npy->Row(2)[0], static_cast<float>(2 * per));
  EXPECT_EQ(npy->Row(1)[per - 1], static_cast<float>(2 * per - 1));
  EXPECT_NE(MessageOf([&] { npy->Row(3); }).find(path.string()), std::string::npos);
  const uint8_t rgb[3] = {0, 0, 0};
  EXPECT_NE(MessageOf([&] { npy->Features(rgb, 1, 1); }).find("read by row"), std::string::npos);
  fs::remove(path);
}

}  // namespace
}  // namespace g2p
