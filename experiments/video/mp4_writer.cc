// Captions and markers drawn with OpenCV, frames written through the media module.
#include "experiments/video/mp4_writer.h"
#include <algorithm>

#include <opencv2/imgproc.hpp>

#include "core/util/check.h"
#include "experiments/media/files.h"

namespace g2p::video {

struct Mp4Writer::Impl {
  media::VideoFile video;
  int width, height, scale;
};

Mp4Writer::Mp4Writer(const std::string& path, int width, int height, double fps, int scale)
    : impl_(new Impl{media::VideoFile(path, fps, width * scale, height * scale), width, height, scale}) {}

Mp4Writer::~Mp4Writer() = default;

void Mp4Writer::Finish() {
  impl_->video.Finish();
}

void Mp4Writer::Write(const std::vector<uint8_t>& rgb, const std::vector<Caption>& captions,
                      const std::vector<Marker>& markers) {
  G2P_CHECK(rgb.size() == static_cast<size_t>(impl_->width * impl_->height * 3), rgb.size());
  cv::Mat in(impl_->height, impl_->width, CV_8UC3, const_cast<uint8_t*>(rgb.data())), bgr, big;
  cv::cvtColor(in, bgr, cv::COLOR_RGB2BGR);
  cv::resize(bgr, big, cv::Size(), impl_->scale, impl_->scale, cv::INTER_NEAREST);
  for (const Marker& m : markers) {
    const cv::Point p(static_cast<int>(m.u * big.cols), static_cast<int>(m.v * big.rows));
    const int r = 4 + static_cast<int>(12 * std::min(1.0f, std::max(0.0f, m.strength)));
    cv::circle(big, p, r, cv::Scalar(0, 0, 0), 3, cv::LINE_AA);
    cv::circle(big, p, r, cv::Scalar(60, 60, 255), 1, cv::LINE_AA);  // red rings: the readout's peaks
  }
  int y = 18;
  for (const Caption& c : captions) {
    const cv::Scalar colour = c.good ? cv::Scalar(80, 220, 80) : cv::Scalar(255, 255, 255);
    cv::putText(big, c.text, cv::Point(6, y), cv::FONT_HERSHEY_SIMPLEX, 0.45, cv::Scalar(0, 0, 0), 3, cv::LINE_AA);
    cv::putText(big, c.text, cv::Point(6, y), cv::FONT_HERSHEY_SIMPLEX, 0.45, colour, 1, cv::LINE_AA);
    y += 18;
  }
  impl_->video.Write(big);
}

}  // namespace g2p::video
