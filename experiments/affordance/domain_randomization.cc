// Randomised lighting, backgrounds and colour.
#include "experiments/affordance/domain_randomization.h"

#include <opencv2/imgproc.hpp>

#include <algorithm>

namespace g2p::affordance {

render::Lighting RandomLighting(Rng& rng) {
  render::Lighting l;
  l.direction = Eigen::Vector3f(static_cast<float>(rng.Uniform(-1, 1)), static_cast<float>(rng.Uniform(-1, 1)),
                                static_cast<float>(rng.Uniform(0.3, 1.2)))
                    .normalized();
  l.colour = Eigen::Vector3f(static_cast<float>(rng.Uniform(0.75, 1.0)), static_cast<float>(rng.Uniform(0.75, 1.0)),
                             static_cast<float>(rng.Uniform(0.75, 1.0)));
  l.intensity = static_cast<float>(rng.Uniform(0.5, 1.0));
  l.ambient = static_cast<float>(rng.Uniform(0.2, 0.5));
  return l;
}

void RandomBackground(render::Frame& frame, const std::vector<int32_t>& ids, Rng& rng) {
  // A smooth random colour field plus a few stripes: texture unlike any kitchen wall.
  cv::Mat small(4, 4, CV_8UC3), field;
  for (int i = 0; i < 48; ++i) small.data[i] = static_cast<uint8_t>(rng.Integer(0, 256));
  cv::resize(small, field, cv::Size(frame.width, frame.height), 0, 0, cv::INTER_CUBIC);
  const int stripes = static_cast<int>(rng.Integer(0, 6));
  for (int s = 0; s < stripes; ++s) {
    const cv::Point a(static_cast<int>(rng.Integer(0, frame.width)), 0),
        b(static_cast<int>(rng.Integer(0, frame.width)), frame.height);
    cv::line(field, a, b,
             cv::Scalar(static_cast<double>(rng.Integer(0, 256)), static_cast<double>(rng.Integer(0, 256)),
                        static_cast<double>(rng.Integer(0, 256))),
             static_cast<int>(rng.Integer(1, 6)));
  }
  for (int i = 0; i < frame.width * frame.height; ++i) {
    const int32_t id = frame.mask[i];
    if (id == render::kBackgroundId || std::find(ids.begin(), ids.end(), id) != ids.end())
      for (int c = 0; c < 3; ++c) frame.rgb[i * 3 + c] = field.data[i * 3 + c];
  }
}

void ColourJitter(render::Frame& frame, Rng& rng) {
  cv::Mat img(frame.height, frame.width, CV_8UC3, frame.rgb.data());
  const double gain = rng.Uniform(0.8, 1.2), bias = rng.Uniform(-20, 20);
  img.convertTo(img, -1, gain, bias);
  if (rng.Bernoulli(0.3)) cv::GaussianBlur(img, img, cv::Size(3, 3), rng.Uniform(0.3, 1.0));
}

}  // namespace g2p::affordance
