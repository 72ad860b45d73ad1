// Finding and loading libg2p_media.so.
#include "experiments/media/files.h"

#include <dlfcn.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <vector>

#include "core/io/atomic_file.h"

#include "core/util/check.h"
#include "experiments/media/module_api.h"

namespace g2p::media {
namespace {

namespace fs = std::filesystem;

constexpr const char* kModuleName = "libg2p_media.so";

// Where the module may be: $G2P_MEDIA_MODULE alone when it is set, else beside the running program,
// then where the build put it (for test programs, which live in sub-folders of the build tree).
std::vector<std::string> Candidates() {
  if (const char* env = std::getenv("G2P_MEDIA_MODULE"); env && *env) return {env};
  std::vector<std::string> paths;
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  if (!ec) paths.push_back((exe.parent_path() / kModuleName).string());
#ifdef G2P_MEDIA_MODULE_BUILD_PATH
  paths.push_back(G2P_MEDIA_MODULE_BUILD_PATH);
#endif
  return paths;
}

const ModuleApi* Load() {
  std::string tried;
  for (const std::string& path : Candidates()) {
    if (void* handle = dlopen(path.c_str(), RTLD_NOW | RTLD_LOCAL)) {
      using Entry = const ModuleApi* (*)();
      const auto entry = reinterpret_cast<Entry>(dlsym(handle, "g2p_media_module"));
      if (!entry) G2P_FAIL(path, ": not a g2p media module (no g2p_media_module symbol)");
      const ModuleApi* api = entry();
      if (api->version != kModuleApiVersion)
        G2P_FAIL(path, ": media module of interface version ", api->version, ", this program needs ", kModuleApiVersion,
                 " (rebuild: scripts/build.sh)");
      return api;  // never closed: the module lives as long as the program
    }
    tried += "\n  " + path + ": " + dlerror();
  }
  G2P_FAIL("cannot load ", kModuleName, ", which writes images and videos (it is built beside g2p; set ",
           "G2P_MEDIA_MODULE to its path if it was moved):", tried);
}

// Loaded once; a failed load throws and is retried by the next call.
const ModuleApi& Module() {
  static const ModuleApi* api = Load();
  return *api;
}

}  // namespace

void WriteImage(const std::string& path, const cv::Mat& bgr) {
  if (!Module().write_image(path.c_str(), bgr)) G2P_FAIL(path, ": could not write the image");
}

namespace {

bool EndsWith(const std::string& s, const std::string& tail) {
  return s.size() >= tail.size() && s.compare(s.size() - tail.size(), tail.size(), tail) == 0;
}

// Whether an mp4 holds its index: OpenCV's writer puts the `moov` box last, on closing, so a file
// cut short by a full disk has none (and no player opens it). Only the file's tail is read.
bool HasIndex(const std::string& path) {
  std::ifstream in(path, std::ios::binary | std::ios::ate);
  const std::streamoff size = in.tellg(), tail = std::min<std::streamoff>(size, 1 << 22);
  std::string bytes(static_cast<size_t>(tail), '\0');
  in.seekg(size - tail);
  in.read(bytes.data(), tail);
  return in && bytes.find("moov") != std::string::npos;
}

}  // namespace

VideoFile::VideoFile(const std::string& path, double fps, int width, int height) : path_(path) {
  if (!EndsWith(path, ".mp4")) G2P_FAIL(path, ": videos are written as mp4: name the file NAME.mp4");
  tmp_ = TemporaryFor(path, ".mp4");  // the extension tells the writer the container
  video_ = Module().open_video(tmp_.c_str(), fps, width, height);
  if (!video_) G2P_FAIL(path, ": cannot open for writing an mp4 video");
}

VideoFile::~VideoFile() {
  if (video_) {
    Module().close_video(video_);
    std::remove(tmp_.c_str());
  }
}

void VideoFile::Write(const cv::Mat& bgr) {
  G2P_CHECK(video_, path_);
  if (!Module().write_frame(video_, bgr)) G2P_FAIL(path_, ": could not write a video frame");
}

void VideoFile::Finish() {
  G2P_CHECK(video_, path_);
  Module().close_video(video_);
  video_ = nullptr;
  std::error_code ec;
  if (fs::file_size(tmp_, ec) == 0 || ec || !HasIndex(tmp_)) {
    std::remove(tmp_.c_str());
    G2P_FAIL(path_, ": the video was not written whole (disk full?); nothing was replaced");
  }
  MoveIntoPlace(tmp_, path_);
}

}  // namespace g2p::media
