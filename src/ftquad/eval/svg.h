#pragma once
// Small SVG drawing helpers for the gait diagrams and the report's charts: plain strings,
// no scripts, so a page opens anywhere offline.
#include <string>
#include <utility>
#include <vector>

namespace ftquad::eval {

std::string xml_escape(const std::string& text);
std::string fmt(double v, int digits = 3);  // shortest form with `digits` significant digits

struct Series {
  std::string name;
  std::vector<std::pair<double, double>> points;
};

// A line chart of several series with axes, ticks and a legend.
std::string line_chart(const std::string& title, const std::string& x_label, const std::string& y_label,
                       const std::vector<Series>& series, int width = 640, int height = 300);
// Grouped bars: one group per label, one bar per series name (values[group][bar]).
std::string bar_chart(const std::string& title, const std::string& y_label, const std::vector<std::string>& groups,
                      const std::vector<std::string>& bars, const std::vector<std::vector<double>>& values,
                      int width = 640, int height = 300);

}  // namespace ftquad::eval
