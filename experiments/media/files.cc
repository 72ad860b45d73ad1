// Finding and loading libg2p_media.so.
#include "experiments/media/files.h"

#include <dlfcn.h>

#include <filesystem>
#include <vector>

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

VideoFile::VideoFile(const std::string& path, double fps, int width, int height)
    : path_(path), video_(Module().open_video(path.c_str(), fps, width, height)) {
  if (!video_) G2P_FAIL(path, ": cannot open for writing an mp4 video");
}

VideoFile::~VideoFile() {
  Module().close_video(video_);
}

void VideoFile::Write(const cv::Mat& bgr) {
  if (!Module().write_frame(video_, bgr)) G2P_FAIL(path_, ": could not write a video frame");
}

}  // namespace g2p::media
