// .npy files: round trips in float32 and float16, a file NumPy wrote, and malformed input.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>

#include "core/io/npy.h"

#include "tests/testing/errors.h"

namespace g2p {
namespace {

std::string Temp(const std::string& name) {
  return (std::filesystem::temp_directory_path() / ("g2p_npy_" + std::to_string(::getpid()) + "_" + name)).string();
}

using testing::ErrorOf;

TEST(Npy, RoundTripsFloat32ExactlyAndFloat16ToHalfPrecision) {
  Tensor t = Tensor::Empty({2, 3, 4});
  for (int64_t i = 0; i < t.numel(); ++i) t.data()[i] = 0.37f * static_cast<float>(i) - 3.0f;
  const std::string a = Temp("a.npy"), b = Temp("b.npy");
  SaveNpy(a, t);
  SaveNpy(b, t, StorageType::kF16);
  const Tensor ra = LoadNpy(a), rb = LoadNpy(b);
  EXPECT_EQ(ra.shape(), t.shape());
  EXPECT_EQ(NpyShape(b), t.shape());
  for (int64_t i = 0; i < t.numel(); ++i) {
    EXPECT_EQ(ra.data()[i], t.data()[i]);
    EXPECT_NEAR(rb.data()[i], t.data()[i], 2e-3 * std::abs(t.data()[i]) + 1e-3);
  }
  EXPECT_EQ(std::filesystem::file_size(a) % 64, (2 * 3 * 4 * 4) % 64);  // the header pads to 64 bytes
  std::filesystem::remove(a);
  std::filesystem::remove(b);
}

TEST(Npy, ReadsAHandWrittenNumpyHeader) {
  // Exactly what numpy.save writes for np.arange(3, dtype='<f4'): version 1.0, 118-byte header.
  std::string dict = "{'descr': '<f4', 'fortran_order': False, 'shape': (3,), }";
  dict += std::string(128 - 10 - dict.size() - 1, ' ') + "\n";
  const std::string path = Temp("numpy.npy");
  {
    std::ofstream out(path, std::ios::binary);
    out.write("\x93NUMPY\x01\x00", 8);
    const uint16_t len = static_cast<uint16_t>(dict.size());
    out.write(reinterpret_cast<const char*>(&len), 2);
    out << dict;
    const float v[3] = {0, 1, 2};
    out.write(reinterpret_cast<const char*>(v), 12);
  }
  const Tensor t = LoadNpy(path);
  EXPECT_EQ(t.shape(), (Shape{3}));
  EXPECT_EQ(t.data()[2], 2.0f);
  std::filesystem::remove(path);
}

TEST(Npy, MalformedFilesAreRefusedNamingTheFileAndTheProblem) {
  const std::string path = Temp("bad.npy");
  SaveNpy(path, Tensor::Zeros({4, 5}));
  std::filesystem::resize_file(path, std::filesystem::file_size(path) - 8);
  std::string e = ErrorOf([&] { LoadNpy(path); });
  EXPECT_NE(e.find(path), std::string::npos) << e;
  EXPECT_NE(e.find("truncated"), std::string::npos) << e;
  std::ofstream(path, std::ios::trunc) << "not numpy at all";
  e = ErrorOf([&] { LoadNpy(path); });
  EXPECT_NE(e.find("magic"), std::string::npos) << e;
  const auto write = [&](const std::string& descr, const std::string& shape, size_t data_bytes) {
    std::ofstream out(path, std::ios::binary | std::ios::trunc);
    std::string dict = "{'descr': '" + descr + "', 'fortran_order': False, 'shape': " + shape + ", }";
    dict += std::string(128 - 10 - dict.size() - 1, ' ') + "\n";
    out.write("\x93NUMPY\x01\x00", 8);
    const uint16_t len = static_cast<uint16_t>(dict.size());
    out.write(reinterpret_cast<const char*>(&len), 2);
    out << dict << std::string(data_bytes, '\0');
  };
  write("<f8", "(1,)", 8);  // float64 is not a feature dtype
  e = ErrorOf([&] { LoadNpy(path); });
  EXPECT_NE(e.find("'<f8'"), std::string::npos) << e;
  // No data, yet strides past int64: the zero does not make the other sizes harmless.
  write("<f4", "(0, 62222222222222226, 271992)", 0);
  e = ErrorOf([&] { LoadNpy(path); });
  EXPECT_NE(e.find("shape (0,62222222222222226,271992) is implausibly large"), std::string::npos) << e;
  std::filesystem::remove(path);
}

}  // namespace
}  // namespace g2p
