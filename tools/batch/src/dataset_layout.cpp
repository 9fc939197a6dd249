#include "varen/tools/batch/dataset_layout.h"

#include <algorithm>
#include <cctype>
#include <filesystem>

#include "varen/model/error.h"

namespace varen::tools {
namespace {

namespace fs = std::filesystem;

std::vector<fs::path> sorted_entries(const fs::path& dir) {
  std::vector<fs::path> entries;
  for (const auto& entry : fs::directory_iterator(dir)) entries.push_back(entry.path());
  std::sort(entries.begin(), entries.end());
  return entries;
}

bool ends_with(const std::string& text, const std::string& suffix) {
  return text.size() >= suffix.size() && text.compare(text.size() - suffix.size(), suffix.size(), suffix) == 0;
}

void read_prototype(const fs::path& dir, DatasetHorse& horse, std::vector<std::string>& notes) {
  std::vector<fs::path> scans;
  std::vector<fs::path> others;
  for (const fs::path& entry : sorted_entries(dir)) {
    if (fs::is_regular_file(entry) && is_scan_file(entry.string()))
      scans.push_back(entry);
    else
      others.push_back(entry);
  }
  if (scans.empty()) {
    notes.push_back(dir.string() +
                    ": no prototype scan (.ply, .pcd, .obj, .off); the horse's sequences cannot be tracked");
    return;
  }
  horse.prototype_scan = scans.front().string();
  for (size_t i = 1; i < scans.size(); ++i)
    notes.push_back(scans[i].string() + ": ignored, the prototype is " + scans.front().filename().string() +
                    " (the first scan in name order)");
  const fs::path landmarks = dir / (scans.front().stem().string() + ".landmarks.json");
  if (fs::is_regular_file(landmarks))
    horse.prototype_landmarks = landmarks.string();
  else
    notes.push_back(horse.prototype_scan + ": no " + landmarks.filename().string() +
                    "; the prototype fit starts from a principal-axes alignment");
  for (const fs::path& other : others) {
    if (other == landmarks) continue;
    if (ends_with(other.filename().string(), ".landmarks.json") && fs::is_regular_file(other))
      notes.push_back(other.string() + ": ignored, landmarks of a scan that is not the prototype");
    else
      notes.push_back(other.string() + ": ignored, not a scan");
  }
}

void read_sequence(const fs::path& dir, DatasetSequence& sequence, std::vector<std::string>& notes) {
  for (const fs::path& entry : sorted_entries(dir)) {
    const std::string file = entry.filename().string();
    if (fs::is_regular_file(entry) && is_scan_file(file)) {
      sequence.frames.push_back({entry.stem().string(), entry.string()});
    } else if (file == "landmarks.json" && fs::is_regular_file(entry)) {
      sequence.landmarks_path = entry.string();
    } else {
      notes.push_back(entry.string() + ": ignored, not a frame scan or landmarks.json");
    }
  }
  for (size_t i = 1; i < sequence.frames.size(); ++i)
    if (sequence.frames[i].name == sequence.frames[i - 1].name)
      notes.push_back(sequence.frames[i].path + ": ignored, another file of the sequence has the stem '" +
                      sequence.frames[i].name + "'");
  sequence.frames.erase(std::unique(sequence.frames.begin(), sequence.frames.end(),
                                    [](const DatasetFrame& a, const DatasetFrame& b) { return a.name == b.name; }),
                        sequence.frames.end());
  if (sequence.frames.empty()) notes.push_back(dir.string() + ": a sequence without frame scans");
}

void read_sequences(const fs::path& dir, DatasetHorse& horse, std::vector<std::string>& notes) {
  for (const fs::path& entry : sorted_entries(dir)) {
    if (!fs::is_directory(entry)) {
      notes.push_back(entry.string() + ": ignored, sequences/ holds one folder per sequence");
      continue;
    }
    DatasetSequence sequence;
    sequence.horse = horse.name;
    sequence.name = entry.filename().string();
    sequence.dir = entry.string();
    read_sequence(entry, sequence, notes);
    if (!sequence.frames.empty()) horse.sequences.push_back(std::move(sequence));
  }
}

}  // namespace

int DatasetLayout::sequence_count() const {
  int count = 0;
  for (const DatasetHorse& horse : horses) count += static_cast<int>(horse.sequences.size());
  return count;
}

int DatasetLayout::frame_count() const {
  int count = 0;
  for (const DatasetHorse& horse : horses)
    for (const DatasetSequence& sequence : horse.sequences) count += static_cast<int>(sequence.frames.size());
  return count;
}

bool is_scan_file(const std::string& path) {
  std::string extension = fs::path(path).extension().string();
  std::transform(extension.begin(), extension.end(), extension.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return extension == ".ply" || extension == ".pcd" || extension == ".obj" || extension == ".off";
}

DatasetLayout read_dataset_layout(const std::string& root) {
  std::error_code error;
  if (!fs::is_directory(root, error))
    throw file_error(root, "not a dataset folder (expected <horse>/prototype/ and <horse>/sequences/)");
  DatasetLayout layout;
  layout.root = root;
  for (const fs::path& entry : sorted_entries(root)) {
    const bool has_prototype = fs::is_directory(entry / "prototype");
    const bool has_sequences = fs::is_directory(entry / "sequences");
    if (!fs::is_directory(entry) || (!has_prototype && !has_sequences)) {
      layout.notes.push_back(entry.string() + ": ignored, not a horse folder (no prototype/ or sequences/)");
      continue;
    }
    DatasetHorse horse;
    horse.name = entry.filename().string();
    if (has_prototype)
      read_prototype(entry / "prototype", horse, layout.notes);
    else
      layout.notes.push_back(entry.string() + ": no prototype/ folder; the horse's sequences cannot be tracked");
    if (has_sequences) read_sequences(entry / "sequences", horse, layout.notes);
    for (const fs::path& other : sorted_entries(entry))
      if (other.filename() != "prototype" && other.filename() != "sequences")
        layout.notes.push_back(other.string() + ": ignored, a horse folder holds prototype/ and sequences/");
    layout.horses.push_back(std::move(horse));
  }
  if (layout.horses.empty())
    throw file_error(
        root, "no horse folders (expected <horse>/prototype/<scan>.ply and <horse>/sequences/<seq>/<frame>.ply)");
  return layout;
}

}  // namespace varen::tools
