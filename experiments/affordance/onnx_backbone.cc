// OpenCV dnn behind the Backbone interface.
#include "experiments/affordance/onnx_backbone.h"

#include <opencv2/dnn.hpp>
#include <opencv2/imgproc.hpp>

#include <mutex>
#include <sstream>

#include "core/util/check.h"

namespace g2p::affordance {
namespace {

class OnnxBackbone final : public Backbone {
 public:
  explicit OnnxBackbone(const OnnxBackboneConfig& c) : c_(c) {
    if (c.layout != "nchw" && c.layout != "tokens")
      G2P_FAIL(c.model, ": layout '", c.layout, "', expected nchw or tokens");
    try {
      net_ = cv::dnn::readNetFromONNX(c.model);
    } catch (const cv::Exception& e) {
      G2P_FAIL(c.model, ": OpenCV cannot read it as ONNX: ", e.what());
    }
    // Run once on a blank image to learn C and check the grid.
    std::vector<uint8_t> blank(static_cast<size_t>(c.input_size * c.input_size * 3), 128);
    channels_ = Run(blank.data(), c.input_size, c.input_size).size(0);
  }
  std::string name() const override { return "onnx:" + c_.model; }
  int64_t channels() const override { return channels_; }
  Tensor Features(const uint8_t* rgb, int width, int height) const override { return Run(rgb, width, height); }

 private:
  Tensor Run(const uint8_t* rgb, int width, int height) const {
    cv::Mat in(height, width, CV_8UC3, const_cast<uint8_t*>(rgb)), resized, f;
    cv::resize(in, resized, cv::Size(c_.input_size, c_.input_size), 0, 0, cv::INTER_AREA);
    resized.convertTo(f, CV_32FC3);
    std::vector<cv::Mat> planes(3);
    cv::split(f, planes);  // RGB order, as the image is RGB
    for (int k = 0; k < 3; ++k) planes[k] = (planes[k] - c_.mean[k]) / c_.std[k];
    cv::Mat blob;
    cv::merge(planes, f);
    blob = cv::dnn::blobFromImage(f);  // [1, 3, H, W], no further scaling or swapping
    cv::Mat out;
    {
      std::lock_guard<std::mutex> lock(mutex_);  // one network, shared: dnn's forward is not reentrant
      net_.setInput(blob);
      out = net_.forward().clone();
    }
    std::vector<int64_t> dims(out.size.p, out.size.p + out.dims);
    const float* data = out.ptr<float>();
    if (c_.layout == "nchw") {
      if (dims.size() != 4 || dims[0] != 1 || dims[2] != kFeatureGrid || dims[3] != kFeatureGrid)
        G2P_FAIL(c_.model, ": output shape ", ToString(Shape(dims.begin(), dims.end())),
                 ", expected (1, C, 16, 16) for layout nchw");
      Tensor t = Tensor::Empty({dims[1], kFeatureGrid, kFeatureGrid});
      std::copy(data, data + t.numel(), t.data());
      return t;
    }
    if (dims.size() != 3 || dims[0] != 1 || (dims[1] != 256 && dims[1] != 257))
      G2P_FAIL(c_.model, ": output shape ", ToString(Shape(dims.begin(), dims.end())),
               ", expected (1, 256 or 257, C) for layout tokens");
    const int64_t skip = dims[1] - 256, ch = dims[2];
    Tensor t = Tensor::Empty({ch, kFeatureGrid, kFeatureGrid});
    for (int64_t tok = 0; tok < 256; ++tok)
      for (int64_t k = 0; k < ch; ++k) t.data()[k * 256 + tok] = data[(tok + skip) * ch + k];
    return t;
  }

  OnnxBackboneConfig c_;
  mutable cv::dnn::Net net_;
  mutable std::mutex mutex_;
  int64_t channels_ = 0;
};

}  // namespace

std::unique_ptr<Backbone> MakeOnnxBackbone(const OnnxBackboneConfig& c) {
  return std::make_unique<OnnxBackbone>(c);
}

namespace {

std::array<double, 3> ThreeValues(const std::string& key, const std::string& text) {
  std::array<double, 3> v{};
  std::istringstream in(text);
  for (double& x : v)
    if (!(in >> x)) G2P_FAIL("backbone onnx: option ", key, " takes three numbers (R G B), got '", text, "'");
  return v;
}

std::unique_ptr<Backbone> OnnxFromOptions(const std::string& model, const BackboneOptions& options) {
  if (model.empty()) G2P_FAIL("backbone 'onnx' needs a model: onnx:MODEL.onnx");
  OnnxBackboneConfig c;
  c.model = model;
  for (const auto& [key, value] : options) {
    if (key == "size") {
      c.input_size = std::stoi(value);
    } else if (key == "layout") {
      c.layout = value;
    } else if (key == "mean") {
      c.mean = ThreeValues(key, value);
    } else if (key == "std") {
      c.std = ThreeValues(key, value);
    } else {
      FailUnknownName("option of backbone onnx", key, {"size", "layout", "mean", "std"});
    }
  }
  return MakeOnnxBackbone(c);
}

const BackboneRegistrar kOnnx("onnx", OnnxFromOptions);

}  // namespace

}  // namespace g2p::affordance
