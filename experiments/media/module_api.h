// The table of functions libg2p_media.so exports: OpenCV's imgcodecs and videoio behind a C entry
// point, so the program finds them with one dlsym. The module never throws across the boundary:
// it reports failure by return value and the caller words the error.
#pragma once

namespace cv {
class Mat;
}

namespace g2p::media {

inline constexpr int kModuleApiVersion = 1;

struct ModuleApi {
  int version;  // kModuleApiVersion of the module's build; a stale module is refused
  // Writes an 8-bit BGR image in the format of the path's extension; false if it could not.
  bool (*write_image)(const char* path, const cv::Mat& bgr);
  // An mp4 (MPEG-4 part 2) video of BGR frames of one size, or nullptr if it cannot be opened.
  void* (*open_video)(const char* path, double fps, int width, int height);
  bool (*write_frame)(void* video, const cv::Mat& bgr);
  void (*close_video)(void* video);
};

}  // namespace g2p::media

extern "C" const g2p::media::ModuleApi* g2p_media_module();
