#include "varen/tools/report/learning_tables.h"

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <sstream>
#include <utility>
#include <vector>

#include "varen/model/error.h"
#include "varen/model/io/json_config.h"
#include "varen/tools/report/base64.h"
#include "varen/tools/report/svg_plot.h"

namespace varen::tools {
namespace {

// The measures in the order of learn-evaluation.md, with their column titles.
const std::vector<std::pair<std::string, std::string>> kMeasures = {
    {"chamfer_mm", "Chamfer"},
    {"mesh_to_scan_mm", "mesh-to-scan"},
    {"to_truth_mm", "to true surface"},
    {"from_truth_mm", "true surface to model"},
    {"offset_error_rms_mm", "offsets vs reference (RMS)"},
    {"normal_offset_error_rms_mm", "along the normals (RMS)"},
    {"within_horse_offset_error_rms_mm", "within each horse (RMS)"},
};

std::string number(const char* format, double value) {
  char buffer[64];
  std::snprintf(buffer, sizeof(buffer), format, value);
  return buffer;
}

std::string table_html(const model::JsonField& table, const std::string& title) {
  std::ostringstream out;
  const int frames = table["frames"].integer();
  out << "<h3>" << escape_html(title) << " (" << frames << " frames)</h3>\n";
  if (frames == 0) return out.str() + "<p class=\"note\">No held-out frame.</p>\n";
  const std::vector<model::JsonField> rows = table["rows"].elements();
  // A measure is shown when the first row has it (learn evaluate writes null for every row alike).
  std::vector<std::pair<std::string, std::string>> shown;
  for (const auto& measure : kMeasures)
    if (!rows.empty() && rows.front().has(measure.first) && !rows.front()[measure.first].value().is_null())
      shown.push_back(measure);
  out << "<table>\n<tr><th class=\"text\">model</th>";
  for (const auto& [key, name] : shown) out << "<th>" << escape_html(name) << " mean</th><th>std</th>";
  out << "</tr>\n";
  for (const model::JsonField& row : rows) {
    out << "<tr><td class=\"text\">" << escape_html(row["name"].text()) << "</td>";
    for (const auto& [key, name] : shown) {
      const model::JsonField summary = row[key];
      if (summary.value().is_number()) {  // One figure over the table's frames, no spread.
        out << "<td>" << number("%.2f", summary.number()) << "</td><td></td>";
        continue;
      }
      out << "<td>" << number("%.2f", summary["mean"].number()) << "</td><td>"
          << number("%.2f", summary["std"].number()) << "</td>";
    }
    out << "</tr>\n";
  }
  out << "</table>\n";
  if (table.has("wilcoxon") && !table["wilcoxon"].value().is_null()) {
    const model::JsonField test = table["wilcoxon"];
    out << "<p class=\"note\">Wilcoxon signed-rank test: p = " << number("%.3g", test["chamfer"]["p_value"].number())
        << " (Chamfer), " << number("%.3g", test["mesh_to_scan"]["p_value"].number()) << " (mesh-to-scan).</p>\n";
  }
  return out.str();
}

// The figure `learn evaluate` drew for table `set`, embedded, or "" when it drew none. The PNG
// sits beside the evaluation file.
std::string figure_html(const model::JsonField& root, const std::string& set, const std::string& source) {
  if (!root.has("figures")) return "";
  for (const model::JsonField& figure : root["figures"].elements()) {
    if (figure["set"].text() != set) continue;
    const std::string file = (std::filesystem::path(source).parent_path() / figure["file"].text()).string();
    std::ifstream in(file, std::ios::binary);
    if (!in) throw file_error(file, "cannot read the learned deformers' figure that " + source + " lists");
    const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    std::string rows;
    for (const model::JsonField& row : figure["rows"].elements()) rows += (rows.empty() ? "" : ", ") + row.text();
    const double clip_mm = figure["clip_mm"].number();
    std::ostringstream out;
    out << "<figure>\n<img alt=\"" << escape_html(set) << "\" src=\"data:image/png;base64," << base64_encode(bytes)
        << "\"/>\n<figcaption>Frame <b>"
        << escape_html(figure["horse"].text() + "/" + figure["sequence"].text() + "/" + figure["frame"].text())
        << "</b>. First line: the scan";
    if (!figure["coloured_row"].value().is_null())
      out << ", " << escape_html(figure["coloured_row"].text())
          << " coloured by body part, and its muscles coloured by the part that moves them most at this pose";
    out << ". Then one line per row (" << escape_html(rows)
        << "): the mesh, and its mesh-to-scan distance over the whole mesh from the side and three-quarter views, "
           "clipped at "
        << number("%g", clip_mm) << " mm.<br/>\n"
        << svg_color_bar(clip_mm, "learned-heat-" + set) << "</figcaption>\n</figure>\n";
    return out.str();
  }
  return "";
}

}  // namespace

std::string learning_tables_html(const nlohmann::json& evaluation, const std::string& source) {
  const model::JsonField root(evaluation, source);
  std::ostringstream out;
  out << "<h2>Learned deformers</h2>\n<p class=\"note\">From <code>" << escape_html(source)
      << "</code> (<code>varen learn evaluate</code>): the held-out frames posed by each row with their params and "
         "the horse's personal shape, in mm over the evaluation subset ("
      << root["subset_vertices"].integer()
      << " vertices). Rows compared by the test: " << escape_html(root["compared"][0].text()) << " and "
      << escape_html(root["compared"][1].text()) << ".</p>\n";
  out << table_html(root["in_shape"], "In-shape (horses trained on, frames held out)")
      << figure_html(root, "in_shape", source);
  out << table_html(root["out_shape"], "Out-shape (horses held out)") << figure_html(root, "out_shape", source);
  return out.str();
}

}  // namespace varen::tools
