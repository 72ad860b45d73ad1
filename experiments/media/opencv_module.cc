// libg2p_media.so: the only code that links OpenCV's imgcodecs and videoio (see files.h for why
// they live in a module). Built as a CMake MODULE and loaded by files.cc on first use.
#include <opencv2/imgcodecs.hpp>
#include <opencv2/videoio.hpp>

#include "experiments/media/module_api.h"

namespace {

bool WriteImage(const char* path, const cv::Mat& bgr) {
  try {
    return cv::imwrite(path, bgr);
  } catch (const cv::Exception&) {  // an unknown extension, an unwritable folder
    return false;
  }
}

void* OpenVideo(const char* path, double fps, int width, int height) {
  auto video = new cv::VideoWriter(path, cv::VideoWriter::fourcc('m', 'p', '4', 'v'), fps, cv::Size(width, height));
  if (video->isOpened()) return video;
  delete video;
  return nullptr;
}

bool WriteFrame(void* video, const cv::Mat& bgr) {
  try {
    static_cast<cv::VideoWriter*>(video)->write(bgr);
    return true;
  } catch (const cv::Exception&) {
    return false;
  }
}

void CloseVideo(void* video) {
  delete static_cast<cv::VideoWriter*>(video);
}

constexpr g2p::media::ModuleApi kApi = {g2p::media::kModuleApiVersion, WriteImage, OpenVideo, WriteFrame, CloseVideo};

}  // namespace

extern "C" __attribute__((visibility("default"))) const g2p::media::ModuleApi* g2p_media_module() {
  return &kApi;
}
