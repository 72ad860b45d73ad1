// safetensors: byte-level format, round trips (F32, F16), and refusal of malformed files.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <set>

#include "core/io/atomic_file.h"
#include "core/io/half.h"
#include "core/io/safetensors.h"
#include "core/nn/layers.h"
#include "core/util/check.h"
#include "tests/testing/tensors.h"

namespace g2p {
namespace {

namespace fs = std::filesystem;

class Safetensors : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("g2p_st_" + std::to_string(::testing::UnitTest::GetInstance()->random_seed()) +
                                        ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string Path(const std::string& name) const { return (dir_ / name).string(); }
  void WriteRaw(const std::string& path, const std::string& header, const std::string& data) const {
    std::ofstream out(path, std::ios::binary);
    const uint64_t n = header.size();
    out.write(reinterpret_cast<const char*>(&n), 8);  // little-endian on x86-64
    out << header << data;
  }
  std::string ErrorOf(const std::string& path) const {
    try {
      LoadSafetensors(path);
    } catch (const Error& e) {
      return e.what();
    }
    return "";
  }
  fs::path dir_;
};

TEST_F(Safetensors, ReadsAHandWrittenFile) {
  // Built by hand from the format's definition, independently of our writer.
  float values[3] = {1.5f, -2.0f, 0.25f};
  WriteRaw(Path("a.safetensors"), R"({"w":{"dtype":"F32","shape":[3],"data_offsets":[0,12]},"__metadata__":{"k":"v"}})",
           std::string(reinterpret_cast<const char*>(values), 12));
  const auto f = LoadSafetensors(Path("a.safetensors"));
  EXPECT_EQ(f.tensors.at("w").ToVector(), std::vector<float>({1.5f, -2.0f, 0.25f}));
  EXPECT_EQ(f.metadata.at("k"), "v");
}

TEST_F(Safetensors, RoundTripF32AndF16) {
  const std::map<std::string, Tensor> t = {{"contact.conv1.weight", testing::RandomTensor({4, 3, 3, 3}, 1)},
                                           {"b", testing::RandomTensor({7}, 2)}};
  SaveSafetensors(Path("f32.safetensors"), t, StorageType::kF32, {{"config_hash", "abc"}});
  const auto f = LoadSafetensors(Path("f32.safetensors"));
  for (const auto& [k, v] : t) EXPECT_EQ(f.tensors.at(k).ToVector(), v.ToVector()) << k;
  EXPECT_EQ(f.metadata.at("config_hash"), "abc");
  SaveSafetensors(Path("f16.safetensors"), t, StorageType::kF16);
  const auto h = LoadSafetensors(Path("f16.safetensors"));
  EXPECT_TRUE(testing::AllClose(h.tensors.at("b"), t.at("b"), 1e-3));
  EXPECT_LT(fs::file_size(Path("f16.safetensors")), fs::file_size(Path("f32.safetensors")));
  // The header is padded to 8 bytes, as the format asks.
  std::ifstream in(Path("f32.safetensors"), std::ios::binary);
  uint64_t n = 0;
  in.read(reinterpret_cast<char*>(&n), 8);
  EXPECT_EQ(n % 8, 0u);
}

TEST_F(Safetensors, ModuleRoundTripUsesPyTorchNames) {
  Rng rng(3);
  nn::Linear a(3, 2, rng), b(3, 2, rng);
  SaveModule(a, Path("m.safetensors"));
  LoadModule(b, Path("m.safetensors"));
  EXPECT_EQ(b.weight.value().ToVector(), a.weight.value().ToVector());
  EXPECT_EQ(LoadSafetensors(Path("m.safetensors")).tensors.count("weight"), 1u);
  nn::Linear c(4, 2, rng);
  try {
    LoadModule(c, Path("m.safetensors"));
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("'weight' has shape (2,3), expected (2,4)"), std::string::npos) << e.what();
  }
}

TEST_F(Safetensors, RefusesMalformedFilesNamingFileAndTensor) {
  const std::string p = Path("bad.safetensors");
  const std::string four(4, '\0');
  auto expect = [&](const std::string& header, const std::string& data, const std::string& needle) {
    WriteRaw(p, header, data);
    const std::string e = ErrorOf(p);
    EXPECT_NE(e.find(p), std::string::npos) << e;
    EXPECT_NE(e.find(needle), std::string::npos) << "wanted '" << needle << "' in: " << e;
  };
  expect("{not json", "", "not valid JSON");
  expect(R"({"w":{"dtype":"I8","shape":[1],"data_offsets":[0,1]}})", "x", "tensor 'w': dtype 'I8' unsupported");
  expect(R"({"w":{"dtype":"F32","shape":[2],"data_offsets":[0,4]}})", four,
         "tensor 'w': data_offsets [0, 4) hold 4 bytes");
  expect(R"({"w":{"dtype":"F32","shape":[1],"data_offsets":[0,4]}})", "",
         "tensor 'w' ends at byte 4 but the data holds 0");
  expect(R"({"w":{"dtype":"F32","shape":[1]}})", four, "tensor 'w': field 'data_offsets'");
  expect(R"({"w":{"dtype":"F32","shape":[1],"data_offsets":[4,8]}})", four + four, "tensor 'w' starts at byte 4");
  expect(R"({"w":{"dtype":"F32","shape":[1],"data_offsets":[0,4]}})", four + four, "4 bytes after the last tensor");
  expect(R"({"w":{"dtype":"F32","shape":[-1],"data_offsets":[0,4]}})", four, "tensor 'w': shape holds");
  // Sizes whose product wraps to 0 bytes, and a zero-sized shape whose strides would overflow.
  expect(R"({"w":{"dtype":"F32","shape":[4611686018427387904,4],"data_offsets":[0,0]}})", "",
         "tensor 'w': shape [4611686018427387904,4] is implausibly large");
  expect(R"({"w":{"dtype":"F32","shape":[0,4611686018427387904,1048576],"data_offsets":[0,0]}})", "",
         "is implausibly large");
  expect(R"({"w":{"dtype":"F32","shape":[18446744073709551615],"data_offsets":[0,0]}})", "", "is implausibly large");
  std::ofstream(p, std::ios::binary | std::ios::trunc) << "abc";
  EXPECT_NE(ErrorOf(p).find("too short"), std::string::npos);
  std::ofstream(p, std::ios::binary | std::ios::trunc) << std::string("\xff\xff\x00\x00\x00\x00\x00\x00{}", 10);
  EXPECT_NE(ErrorOf(p).find("truncated or not safetensors"), std::string::npos);
  EXPECT_NE(ErrorOf(Path("missing.safetensors")).find("cannot open"), std::string::npos);
}

TEST_F(Safetensors, ADirectoryIsRefusedByName) {
  fs::create_directories(Path("run"));
  EXPECT_NE(ErrorOf(Path("run")).find("run: is a directory (expected a .safetensors file"), std::string::npos)
      << ErrorOf(Path("run"));
}

TEST_F(Safetensors, FailedWriteLeavesThePreviousFileIntact) {
  const std::string p = Path("keep.safetensors");
  SaveSafetensors(p, {{"w", Tensor::Full({2}, 1.0f)}});
  EXPECT_THROW(SaveSafetensors(p, {{"__metadata__", Tensor::Zeros({1})}}), Error);
  // A writer that dies half-way: the temporary is removed and the old file survives.
  EXPECT_THROW(WriteAtomically(p,
                               [](const std::string& tmp) {
                                 std::ofstream(tmp) << "half a file";
                                 throw Error("killed");
                               }),
               Error);
  EXPECT_EQ(LoadSafetensors(p).tensors.at("w").ToVector(), std::vector<float>({1.0f, 1.0f}));
  for (const auto& e : fs::directory_iterator(dir_)) EXPECT_EQ(e.path().filename(), "keep.safetensors");
}

TEST_F(Safetensors, ADeadWritersTemporariesGoAtTheFirstWriteIntoTheirFolder) {
  const pid_t child = ::fork();  // a PID that is certainly no longer running
  if (child == 0) ::_exit(0);
  ::waitpid(child, nullptr, 0);
  const std::string dead = std::to_string(child), live = std::to_string(::getppid());
  for (const std::string name :
       {"a.npy.tmp." + dead, "b.json.tmp." + dead, "c.npy.tmp." + live, std::string("d.tmp.notapid")})
    std::ofstream(Path(name)) << "partial";
  SaveSafetensors(Path("e.safetensors"), {{"w", Tensor::Full({2}, 1.0f)}});
  std::set<std::string> left;
  for (const auto& e : fs::directory_iterator(dir_)) left.insert(e.path().filename().string());
  // Any dead writer's temp in the folder is garbage; a live process's and other names stay.
  EXPECT_EQ(left, (std::set<std::string>{"c.npy.tmp." + live, "d.tmp.notapid", "e.safetensors"}));
}

TEST(Half, ExhaustiveRoundTripAndKnownValues) {
  for (uint32_t h = 0; h < 0x10000; ++h) {
    const bool nan = ((h >> 10) & 0x1f) == 0x1f && (h & 0x3ff);
    if (!nan) {
      ASSERT_EQ(FloatToHalf(HalfToFloat(static_cast<uint16_t>(h))), h) << h;
    }
  }
  EXPECT_EQ(FloatToHalf(1.0f), 0x3c00);
  EXPECT_EQ(FloatToHalf(65504.0f), 0x7bff);
  EXPECT_EQ(FloatToHalf(1e6f), 0x7c00);
  EXPECT_EQ(FloatToHalf(0.1f), 0x2e66);
  EXPECT_EQ(FloatToHalf(std::ldexp(1.0f, -24)), 0x0001);
  EXPECT_EQ(FloatToHalf(std::ldexp(1.0f, -25)), 0x0000);  // tie, to even
  EXPECT_EQ(FloatToHalf(std::ldexp(1.5f, -25)), 0x0001);
  EXPECT_EQ(FloatToHalf(1.0f + std::ldexp(1.0f, -11)), 0x3c00);  // tie, to even
  EXPECT_EQ(FloatToHalf(1.0f + 3 * std::ldexp(1.0f, -11)), 0x3c02);
}

}  // namespace
}  // namespace g2p
