#include "varen/tools/report/svg_plot.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>

#include "varen/tools/render/heat_map.h"

namespace varen::tools {
namespace {

std::string format(const char* pattern, double value) {
  char buffer[64];
  std::snprintf(buffer, sizeof(buffer), pattern, value);
  return buffer;
}

// The smallest 1, 2 or 5 times a power of ten that is at least `value` (positive).
double nice_ceiling(double value) {
  const double power = std::pow(10.0, std::floor(std::log10(value)));
  for (double step : {1.0, 2.0, 5.0, 10.0}) {
    if (step * power >= value * (1.0 - 1e-12)) return step * power;
  }
  return 10.0 * power;
}

}  // namespace

std::string escape_html(const std::string& text) {
  std::string out;
  out.reserve(text.size());
  for (char c : text) {
    switch (c) {
      case '&':
        out += "&amp;";
        break;
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '"':
        out += "&quot;";
        break;
      case '\'':
        out += "&#39;";
        break;
      default:
        out += c;
    }
  }
  return out;
}

std::string svg_line_plot(const std::vector<PlotSeries>& series, const std::vector<std::string>& x_labels,
                          const PlotOptions& options) {
  const double left = 52, right = 12, top = 26, bottom = 34;
  const double plot_w = options.width - left - right, plot_h = options.height - top - bottom;
  size_t count = x_labels.size();
  double top_value = 0.0;
  for (const PlotSeries& s : series) {
    count = std::max(count, s.values.size());
    for (double v : s.values) {
      if (std::isfinite(v)) top_value = std::max(top_value, v);
    }
  }
  top_value = nice_ceiling(top_value > 0.0 ? top_value : 1.0);
  const auto x_of = [&](size_t i) {
    return left + (count > 1 ? plot_w * static_cast<double>(i) / static_cast<double>(count - 1) : plot_w / 2);
  };
  const auto y_of = [&](double v) { return top + plot_h * (1.0 - std::clamp(v / top_value, 0.0, 1.0)); };

  std::ostringstream svg;
  svg << "<svg width=\"" << options.width << "\" height=\"" << options.height << "\" viewBox=\"0 0 " << options.width
      << ' ' << options.height << "\" font-size=\"11\">\n";
  svg << "<rect x=\"" << left << "\" y=\"" << top << "\" width=\"" << plot_w << "\" height=\"" << plot_h
      << "\" fill=\"none\" stroke=\"#999\"/>\n";
  for (int t = 0; t <= 4; ++t) {
    const double v = top_value * t / 4.0;
    const double y = y_of(v);
    svg << "<line x1=\"" << left << "\" y1=\"" << y << "\" x2=\"" << left + plot_w << "\" y2=\"" << y
        << "\" stroke=\"#e4e4e4\"/><text x=\"" << left - 4 << "\" y=\"" << y + 4 << "\" text-anchor=\"end\">"
        << format(top_value < 10 ? "%.1f" : "%.0f", v) << "</text>\n";
  }
  svg << "<text x=\"12\" y=\"" << top + plot_h / 2 << "\" transform=\"rotate(-90 12 " << top + plot_h / 2
      << ")\" text-anchor=\"middle\">" << escape_html(options.y_label) << "</text>\n";
  const size_t label_step = std::max<size_t>(1, (x_labels.size() + 9) / 10);
  for (size_t i = 0; i < x_labels.size(); i += label_step) {
    svg << "<text x=\"" << x_of(i) << "\" y=\"" << top + plot_h + 14 << "\" text-anchor=\"middle\">"
        << escape_html(x_labels[i]) << "</text>\n";
  }
  for (int i : options.marked) {
    if (i < 0 || static_cast<size_t>(i) >= count) continue;
    const double x = x_of(static_cast<size_t>(i)), y = top + plot_h;
    svg << "<path d=\"M" << x - 4 << ' ' << y - 4 << " L" << x + 4 << ' ' << y + 4 << " M" << x - 4 << ' ' << y + 4
        << " L" << x + 4 << ' ' << y - 4 << "\" stroke=\"#d62728\" stroke-width=\"2\"/>\n";
  }
  double legend_x = left;
  for (const PlotSeries& s : series) {
    std::vector<std::string> run;
    const auto flush = [&] {
      if (run.size() == 1) {
        const std::string& p = run.front();
        const size_t comma = p.find(',');
        svg << "<circle cx=\"" << p.substr(0, comma) << "\" cy=\"" << p.substr(comma + 1) << "\" r=\"2.5\" fill=\""
            << escape_html(s.color) << "\"/>\n";
      } else if (run.size() > 1) {
        svg << "<polyline fill=\"none\" stroke=\"" << escape_html(s.color) << "\" stroke-width=\"1.8\" points=\"";
        for (size_t k = 0; k < run.size(); ++k) svg << (k ? " " : "") << run[k];
        svg << "\"/>\n";
      }
      run.clear();
    };
    for (size_t i = 0; i < s.values.size(); ++i) {
      if (std::isfinite(s.values[i])) {
        run.push_back(format("%.1f", x_of(i)) + "," + format("%.1f", y_of(s.values[i])));
      } else {
        flush();
      }
    }
    flush();
    svg << "<rect x=\"" << legend_x << "\" y=\"8\" width=\"14\" height=\"4\" fill=\"" << escape_html(s.color)
        << "\"/><text x=\"" << legend_x + 18 << "\" y=\"14\">" << escape_html(s.name) << "</text>\n";
    legend_x += 30 + 6.5 * static_cast<double>(s.name.size());
  }
  svg << "</svg>\n";
  return svg.str();
}

std::string svg_color_bar(double clip_mm, const std::string& id) {
  std::ostringstream svg;
  svg << "<svg width=\"320\" height=\"40\" viewBox=\"0 0 320 40\" font-size=\"11\">\n<defs><linearGradient id=\"" << id
      << "\" x1=\"0\" x2=\"1\" y1=\"0\" y2=\"0\">";
  for (const auto& [t, color] : heat_map_stops()) {
    char rgb[32];
    std::snprintf(rgb, sizeof(rgb), "#%02x%02x%02x", static_cast<int>(std::lround(255 * color(0))),
                  static_cast<int>(std::lround(255 * color(1))), static_cast<int>(std::lround(255 * color(2))));
    svg << "<stop offset=\"" << t << "\" stop-color=\"" << rgb << "\"/>";
  }
  svg << "</linearGradient></defs>\n<rect x=\"10\" y=\"4\" width=\"280\" height=\"14\" fill=\"url(#" << id
      << ")\" stroke=\"#888\"/>\n";
  for (int t = 0; t <= 4; ++t) {
    const double x = 10 + 280.0 * t / 4.0;
    svg << "<text x=\"" << x << "\" y=\"32\" text-anchor=\"middle\">" << (t == 4 ? "&#8805;" : "")
        << format("%g", clip_mm * t / 4.0) << (t == 4 ? " mm" : "") << "</text>\n";
  }
  svg << "</svg>\n";
  return svg.str();
}

}  // namespace varen::tools
