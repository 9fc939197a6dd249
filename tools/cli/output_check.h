#pragma once
// A command never writes over one of its inputs, nor twice to one file: the outputs it will write
// are checked against its inputs and each other before any work starts.

#include <string>
#include <vector>

namespace varen::cli {

struct OutputFile {
  std::string path;
  // The input the output is made from (named when two outputs collide); may be empty.
  std::string from;
};

// Whether `a` and `b` name the same file: std::filesystem::equivalent when both exist (links
// included), else their weakly canonical forms are equal.
bool same_file(const std::string& a, const std::string& b);

// Throws varen::Error when an output is the same file as an input ("<output>: would overwrite the
// input <input>") or as another output ("<output>: would be written twice, for <from> and
// <from>" / "... (also as <other>)"). Empty paths are skipped.
void check_outputs(const std::vector<std::string>& inputs, const std::vector<OutputFile>& outputs);

// Throws varen::Error when the output folder `out` is the input folder `input` or lies inside it
// ("<out>: the output folder would be inside the input folder <input>"): a batch run writes files
// named like its inputs (<horse>/prototype/scan.ply), which would overwrite them, and the next
// run would read its own outputs as input.
void check_output_folder(const std::string& input, const std::string& out);

// Throws varen::Error when `input` is the output folder `out` or lies inside it ("<out>: would
// replace the folder holding the input <input>"): a command that writes a whole folder at once
// (varen model convert --layout varen) replaces what the folder held.
void check_input_outside_output_folder(const std::string& input, const std::string& out);

}  // namespace varen::cli
