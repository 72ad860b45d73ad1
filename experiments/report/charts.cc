// Bars and curves on an OpenCV canvas.
#include "experiments/report/charts.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <iterator>
#include <opencv2/imgproc.hpp>

#include "core/util/check.h"
#include "experiments/media/files.h"

namespace g2p::report {
namespace {

const cv::Scalar kColours[] = {{180, 119, 31},  {14, 127, 255}, {44, 160, 44},   {40, 39, 214},
                               {189, 103, 148}, {75, 86, 140},  {194, 119, 227}, {127, 127, 127}};
constexpr int kW = 960, kH = 420, kLeft = 60, kRight = 20, kTop = 40, kBottom = 90;

void Text(cv::Mat& m, const std::string& s, cv::Point p, double scale = 0.45, cv::Scalar c = {0, 0, 0}) {
  cv::putText(m, s, p, cv::FONT_HERSHEY_SIMPLEX, scale, c, 1, cv::LINE_AA);
}

template <typename T>
std::vector<std::string> Distinct(const std::vector<T>& items, std::string T::*field) {
  std::vector<std::string> out;
  for (const T& x : items)
    if (std::find(out.begin(), out.end(), x.*field) == out.end()) out.push_back(x.*field);
  return out;
}

void Legend(cv::Mat& m, const std::vector<std::string>& names) {
  int x = kLeft;
  for (size_t i = 0; i < names.size(); ++i) {
    cv::rectangle(m, {x, kH - 22}, {x + 12, kH - 10}, kColours[i % 8], cv::FILLED);
    Text(m, names[i], {x + 16, kH - 11});
    x += 30 + 8 * static_cast<int>(names[i].size());
  }
}

void Write(const cv::Mat& m, const std::string& png) {
  media::WriteImage(png, m);
}

}  // namespace

void DrawBars(const std::vector<Bar>& bars, const std::string& title, const std::string& png) {
  cv::Mat m(kH, kW, CV_8UC3, cv::Scalar(255, 255, 255));
  Text(m, title, {kLeft, 24}, 0.55);
  const std::vector<std::string> groups = Distinct(bars, &Bar::group), series = Distinct(bars, &Bar::series);
  const int plot_h = kH - kTop - kBottom, y0 = kTop + plot_h;
  const auto y_of = [&](double v) {
    return y0 - static_cast<int>(plot_h * std::clamp(v, 0.0, 100.0) / 100.0);
  };
  for (int v = 0; v <= 100; v += 25) {
    cv::line(m, {kLeft, y_of(v)}, {kW - kRight, y_of(v)}, {225, 225, 225});
    Text(m, std::to_string(v), {kLeft - 32, y_of(v) + 4});
  }
  if (!groups.empty() && !series.empty()) {
    const double gw = static_cast<double>(kW - kLeft - kRight) / groups.size();
    const double bw = 0.8 * gw / series.size();
    for (const Bar& b : bars) {
      const int g = static_cast<int>(std::find(groups.begin(), groups.end(), b.group) - groups.begin());
      const int s = static_cast<int>(std::find(series.begin(), series.end(), b.series) - series.begin());
      const int x = kLeft + static_cast<int>(g * gw + 0.1 * gw + s * bw);
      cv::rectangle(m, {x, y_of(b.value)}, {x + static_cast<int>(bw) - 2, y0}, kColours[s % 8], cv::FILLED);
      const int cx = x + static_cast<int>(bw / 2);
      if (b.error > 0) cv::line(m, {cx, y_of(b.value - b.error)}, {cx, y_of(b.value + b.error)}, {0, 0, 0});
      if (b.paper >= 0) cv::drawMarker(m, {cx, y_of(b.paper)}, {0, 0, 0}, cv::MARKER_DIAMOND, 9, 2);
    }
    for (size_t g = 0; g < groups.size(); ++g)
      Text(m, groups[g], {kLeft + static_cast<int>(g * gw + 0.1 * gw), y0 + 18});
  }
  Legend(m, series);
  Write(m, png);
}

void DrawCurves(const std::vector<Curve>& curves, const std::string& title, const std::string& png) {
  // Losses span decades (ACT's KL term starts near 100), so the y axis is logarithmic.
  cv::Mat m(kH, kW, CV_8UC3, cv::Scalar(255, 255, 255));
  Text(m, title + " (log scale)", {kLeft, 24}, 0.55);
  double x_max = 1, lo = 1e30, hi = -1e30;
  for (const Curve& c : curves)
    for (const auto& [x, y] : c.points)
      if (y > 0) x_max = std::max(x_max, x), lo = std::min(lo, std::log10(y)), hi = std::max(hi, std::log10(y));
  if (lo > hi) lo = -1, hi = 1;
  lo = std::floor(lo), hi = std::max(lo + 1, std::ceil(hi));
  const int plot_h = kH - kTop - kBottom, y0 = kTop + plot_h, plot_w = kW - kLeft - kRight;
  const auto at = [&](double x, double y) {
    const double l = std::log10(std::max(y, 1e-30));
    return cv::Point(kLeft + static_cast<int>(plot_w * x / x_max),
                     y0 - static_cast<int>(plot_h * (l - lo) / (hi - lo)));
  };
  for (double d = lo; d <= hi; ++d) {
    const int y = y0 - static_cast<int>(plot_h * (d - lo) / (hi - lo));
    cv::line(m, {kLeft, y}, {kW - kRight, y}, {225, 225, 225});
    Text(m, "1e" + std::to_string(static_cast<int>(d)), {8, y + 4});
  }
  cv::line(m, {kLeft, y0}, {kW - kRight, y0}, {0, 0, 0});
  Text(m, "step " + std::to_string(static_cast<long long>(x_max)), {kW - kRight - 90, y0 + 18});
  std::vector<std::string> names;
  for (size_t i = 0; i < curves.size(); ++i) {
    names.push_back(curves[i].name);
    for (size_t k = 1; k < curves[i].points.size(); ++k)
      cv::line(m, at(curves[i].points[k - 1].first, curves[i].points[k - 1].second),
               at(curves[i].points[k].first, curves[i].points[k].second), kColours[i % 8], 1, cv::LINE_AA);
  }
  Legend(m, names);
  Write(m, png);
}

std::string Base64File(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  static const char* table = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  for (size_t i = 0; i < bytes.size(); i += 3) {
    const uint32_t b0 = static_cast<unsigned char>(bytes[i]);
    const uint32_t b1 = i + 1 < bytes.size() ? static_cast<unsigned char>(bytes[i + 1]) : 0;
    const uint32_t b2 = i + 2 < bytes.size() ? static_cast<unsigned char>(bytes[i + 2]) : 0;
    const uint32_t v = (b0 << 16) | (b1 << 8) | b2;
    out += table[(v >> 18) & 63];
    out += table[(v >> 12) & 63];
    out += i + 1 < bytes.size() ? table[(v >> 6) & 63] : '=';
    out += i + 2 < bytes.size() ? table[v & 63] : '=';
  }
  return out;
}

}  // namespace g2p::report
