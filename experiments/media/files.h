// Image and video files. OpenCV's imgcodecs and videoio bring ~190 shared libraries with them
// (GDAL, FFmpeg, GStreamer, ...): linked into g2p, the dynamic loader spent 0.35 s resolving them
// at every start, most of a short command's time. They live in a module, libg2p_media.so beside
// the program, loaded the first time a picture or a video is written; commands that write none
// never load it.
#pragma once

#include <string>

namespace cv {
class Mat;
}

namespace g2p::media {

// Writes an 8-bit BGR image in the format of the path's extension (.png); throws naming the path.
void WriteImage(const std::string& path, const cv::Mat& bgr);

// An mp4 (MPEG-4 part 2) video of BGR frames of one size, written as every other file is:
// into a temporary sibling, moved over PATH by Finish() once complete and on disk, so a killed or
// failed write leaves the file that was there (if any) and never half of one. Destroyed without
// Finish() (an error on the way), the temporary is removed.
class VideoFile {
 public:
  VideoFile(const std::string& path, double fps, int width, int height);  // PATH must end in .mp4
  ~VideoFile();
  VideoFile(const VideoFile&) = delete;
  VideoFile& operator=(const VideoFile&) = delete;
  void Write(const cv::Mat& bgr);  // throws naming the path
  // Closes the video, checks it is whole (its index, the `moov` box, written: a full disk cuts it
  // off) and moves it into place; throws naming the path otherwise.
  void Finish();

 private:
  std::string path_, tmp_;
  void* video_;
};

}  // namespace g2p::media
