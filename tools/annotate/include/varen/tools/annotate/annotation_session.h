#pragma once
// The scans one `varen annotate` session annotates, and the saving of their landmarks: what the
// server (annotate_server.h) hands to the page and checks before anything is written.
//
// Coordinates between the page and the session are in each scan's file units (mm for a
// millimetre scan, as the page shows them); a scan's landmark file is written in those units too
// ("units": "mm" or "m"), a sequence's file keeps its own, both in the format `varen fit` and
// `varen register` read (landmarks.h).

#include <Eigen/Core>
#include <mutex>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "varen/model/body_model.h"
#include "varen/model/io/units.h"
#include "varen/registration/landmarks.h"

namespace varen::tools {

// One scan to annotate and where its landmarks go.
struct AnnotationItem {
  std::string scan_path;
  // A registration of the scan shown with it (metres, the scan's frame), or empty.
  std::string mesh_path;
  // The landmark file saving writes: `<scan stem>.landmarks.json` for one scan, the sequence's
  // `landmarks.json` for a sequence frame.
  std::string landmarks_path;
  // The frame stem when the item is a sequence frame: its landmarks are the entry of that stem in
  // the sequence file (frame stem -> landmarks) and the other frames' entries are kept.
  std::string frame_stem;
  // Why the scan is to be annotated (the flags of a run's frame), shown in the page; may be empty.
  std::string note;
};

// The item for one scan given on the command line. The landmark file is `landmarks_path` when
// given, else `<scan dir>/<scan stem>.landmarks.json`; a scan in the batch layout's sequence folder
// (`.../sequences/<seq>/<frame>.ply`) is a sequence frame whose landmarks go to the sequence's
// `landmarks.json` (or `landmarks_path`) under its stem. The mesh is `model.ply` beside the scan
// (a `varen register` frame folder) when there is one.
AnnotationItem scan_item(const std::string& scan_path, const std::string& landmarks_path = "");

class AnnotationSession {
 public:
  // Reads every item's scan (`units` as --units: Auto decides per scan) and mesh, and checks that
  // its existing landmark file, if any, reads with the model's names. Throws varen::Error naming
  // the file for a scan that cannot be read or has no points, an unreadable mesh or landmark file,
  // two items with the same scan, or an empty item list.
  AnnotationSession(const model::BodyModel& model, std::vector<AnnotationItem> items,
                    model::Units units = model::Units::Auto);

  const std::vector<AnnotationItem>& items() const { return items_; }

  // The item whose scan is `path` (compared as files, so any spelling of the path matches), or
  // nothing: the only files the server will read for a request.
  std::optional<size_t> find_item(const std::string& path) const;

  // For the page: {"landmarks": [model landmark names, sorted], "items": [{"scan", "units" ("m" |
  // "mm"), "points", "mesh" (bool), "landmarks_path", "frame", "note", "landmarks": {name: [x, y,
  // z] in the scan's units, as saved so far}}]}.
  nlohmann::json describe() const;

  // Item `index`'s scan points as little-endian float32 x, y, z (the scan's units, file order).
  std::string scan_bytes(size_t index) const;
  // Item `index`'s mesh: uint32 vertex count V, uint32 triangle count F, V x 3 float32 (the scan's
  // units), F x 3 uint32, little-endian. Empty when the item has no mesh.
  std::string mesh_bytes(size_t index) const;

  // Checks `request` ({"units": "m" | "mm", "landmarks": {name: [x, y, z]}}, the landmark file's
  // own layout) and writes it as item `index`'s landmarks, replacing what was saved before for
  // that scan (for a sequence frame: its entry; the other frames' entries keep their numbers). Returns the
  // path written. Throws varen::Error, with nothing written, for: an unknown landmark name, a point
  // that is not three finite numbers, no landmarks, or a point outside the scan's bounding box
  // grown by a tenth of its diagonal (a point in the wrong unit, or not on this scan).
  std::string save(size_t index, const nlohmann::json& request);

 private:
  struct LoadedScan {
    Eigen::MatrixX3d points;         // File units.
    double metres_per_unit;          // 1 or 1e-3.
    Eigen::MatrixX3d mesh_vertices;  // File units; empty without a mesh.
    Eigen::MatrixX3i mesh_faces;
  };

  registration::Landmarks saved_landmarks(size_t index) const;  // Metres; caller holds files_mutex_.

  const model::BodyModel& model_;
  std::vector<AnnotationItem> items_;
  std::vector<LoadedScan> scans_;
  // Saving reads and rewrites landmark files; one request at a time touches them.
  mutable std::mutex files_mutex_;
};

}  // namespace varen::tools
