// An mp4 writer for RGB frames with text overlays, OpenCV behind a pimpl so that callers do
// not include OpenCV.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace g2p::video {

struct Caption {
  std::string text;
  bool good = false;  // drawn green (else white); for a success flag
};

// A point on the frame: (u, v) in [0, 1] of width and height; drawn as a ring whose radius grows
// with `strength` in [0, 1] (a readout peak's probability mass).
struct Marker {
  float u = 0, v = 0, strength = 1;
};

class Mp4Writer {
 public:
  // scale: frames are enlarged (nearest neighbour) so 128-pixel frames and their text are legible.
  Mp4Writer(const std::string& path, int width, int height, double fps, int scale = 3);
  ~Mp4Writer();
  void Write(const std::vector<uint8_t>& rgb, const std::vector<Caption>& captions,
             const std::vector<Marker>& markers = {});
  // The video complete and in place (media::VideoFile::Finish); without it the file is not written.
  void Finish();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace g2p::video
