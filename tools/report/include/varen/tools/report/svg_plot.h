#pragma once
// Small inline-SVG line plots for the report: no scripts, no external files, text in the page's font.

#include <string>
#include <vector>

namespace varen::tools {

struct PlotSeries {
  std::string name;   // Legend text.
  std::string color;  // Any SVG colour ("#1f77b4").
  // One value per x position; NaN leaves a gap (the polyline is split there).
  std::vector<double> values;
};

struct PlotOptions {
  int width = 640;   // Pixels.
  int height = 220;  // Pixels.
  std::string y_label = "mm";
  // Positions (indices into the series) to mark with a red cross on the x axis, e.g. failed frames.
  std::vector<int> marked;
};

// An <svg> element plotting every series against its index, y from 0 to a rounded maximum, with
// ticks, a legend and `x_labels` (one per index; shown thinned out when crowded). Each contiguous
// run of finite values is one <polyline>; a single finite value is drawn as a dot.
std::string svg_line_plot(const std::vector<PlotSeries>& series, const std::vector<std::string>& x_labels,
                          const PlotOptions& options = {});

// An <svg> colour bar of the heat map (render/heat_map.h) from 0 to `clip_mm`, ticked in mm, the
// top marked as "clip_mm and above". `id` names its gradient and must be unique within the page.
std::string svg_color_bar(double clip_mm, const std::string& id);

// Escapes &, <, >, " and ' for HTML and SVG text and attribute values.
std::string escape_html(const std::string& text);

}  // namespace varen::tools
