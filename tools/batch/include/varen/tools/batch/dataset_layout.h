#pragma once
// The input layout of a batch registration, as found on disk:
//
//   DATASET/<horse>/prototype/<scan>.ply            (+ <scan>.landmarks.json: the model's landmarks)
//   DATASET/<horse>/sequences/<seq>/<frame>.ply     (also .pcd, .obj, .off)
//   DATASET/<horse>/sequences/<seq>/landmarks.json  (optional: frame stem -> landmarks)
//
// Anything else (a ground-truth folder, stray files, a second prototype scan) is ignored and
// described by one note each, so a user sees what the run did not look at. Names are sorted
// (byte order), which makes frames play in time order when their stems are zero-padded.

#include <string>
#include <vector>

namespace varen::tools {

struct DatasetFrame {
  std::string name;  // File stem, e.g. "frame_000012": the key of the sequence's landmarks.
  std::string path;
};

struct DatasetSequence {
  std::string horse;
  std::string name;
  std::string dir;
  std::string landmarks_path;  // Empty when the sequence has no landmarks.json.
  std::vector<DatasetFrame> frames;
  // "<horse>/<name>": the sequence's identity in shards, logs and summaries.
  std::string key() const { return horse + "/" + name; }
};

struct DatasetHorse {
  std::string name;
  std::string prototype_scan;       // Empty when prototype/ holds no scan.
  std::string prototype_landmarks;  // Empty when the scan has no <stem>.landmarks.json.
  std::vector<DatasetSequence> sequences;
};

struct DatasetLayout {
  std::string root;
  std::vector<DatasetHorse> horses;
  std::vector<std::string> notes;  // One sentence per ignored entry, naming its path.
  int sequence_count() const;
  int frame_count() const;
};

// Reads the layout under `root`. A folder directly under `root` is a horse when it holds
// `prototype/` or `sequences/`. Throws varen::Error when `root` is not a folder or holds no horse.
DatasetLayout read_dataset_layout(const std::string& root);

// True for the scan extensions the readers know (.ply, .pcd, .obj, .off; any case).
bool is_scan_file(const std::string& path);

}  // namespace varen::tools
