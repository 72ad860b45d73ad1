// The report's pictures, drawn with OpenCV: grouped bars (with error bars and the paper's value
// as a marker) and line plots; and PNG files as base64 for a self-contained HTML page.
#pragma once

#include <string>
#include <utility>
#include <vector>

namespace g2p::report {

struct Bar {
  std::string group, series;  // x group (a task), bar within it (a method)
  double value = 0, error = 0;
  double paper = -1;  // −1: none
};
void DrawBars(const std::vector<Bar>& bars, const std::string& title, const std::string& png);

struct Curve {
  std::string name;
  std::vector<std::pair<double, double>> points;
};
void DrawCurves(const std::vector<Curve>& curves, const std::string& title, const std::string& png);

std::string Base64File(const std::string& path);

}  // namespace g2p::report
