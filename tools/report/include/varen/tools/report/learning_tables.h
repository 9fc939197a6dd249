#pragma once
// The report's section on learned pose-dependent deformers: the paper's Tables 1 and 2 as
// `varen learn evaluate` wrote them (OUT/learn-evaluation.json, docs/FORMATS.md "Learned
// models"), one table per test set with each row's mean and std of every measure it holds
// (Chamfer, mesh-to-scan, and with ground truth or a reference the distances to the true surface
// and the offsets against the reference), the Wilcoxon test under it, and the figure `learn
// evaluate` drew for the table (report/learning_figure.h), embedded from the PNG beside the file.

#include <nlohmann/json.hpp>
#include <string>

namespace varen::tools {

// The section's HTML (an <h2> and the tables). `evaluation` is the parsed file, `source` its path
// for errors. Throws varen::Error naming `source` and the key when a table, row or measure is
// missing or not a number, and naming a listed figure's PNG when it cannot be read.
std::string learning_tables_html(const nlohmann::json& evaluation, const std::string& source);

}  // namespace varen::tools
