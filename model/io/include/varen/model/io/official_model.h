#pragma once
// Loading the body models as their authors publish them (FORMATS.md sections 1 and 2):
// the VAREN download (VAREN.pkl + varen.pth) and single SMPL-family pickles (VAREN.pkl,
// HSMAL.pkl, SMAL.pkl). Both go through the restricted readers (pickle_reader.h,
// torch_checkpoint.h), so a downloaded file can never run code.
//
// Keys the toolkit does not use are reported once per key on stderr ("warning: ...") and
// otherwise ignored; a missing or malformed key the model needs throws varen::Error naming the
// file and the key. Every result has passed BodyModel::validate.

#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "varen/model/body_model.h"

namespace varen::model {

// The parts whose vertices carry the VAREN muscle deformer, in the order the reference
// concatenates them (FORMATS.md section 2).
const std::vector<std::string>& varen_muscle_parts();

// An SMPL-family pickle as one model without a muscle deformer: v_template, f, shapedirs,
// posedirs (SMPL pose blend shapes, when present), J_regressor (sparse or dense), kintree_table,
// weights; parts, part2vertices (or part2bodyPoints) and muscle_labels when present.
// Joint names come from `parts` (name -> joint index) when it names every joint, otherwise they
// are "joint_0", "joint_1", ... The model is named after the file stem ("HSMAL").
BodyModel load_smpl_pickle(const std::string& path);

// The official VAREN download folder: the pickle (VAREN.pkl) and the muscle deformer checkpoint
// (varen.pth), names matched case-insensitively. The muscle deformer replaces the pose blend
// shapes, so posedirs is not loaded. Throws when either file is missing.
BodyModel load_varen_download(const std::string& directory);

// The muscle deformer of checkpoint `pth_path` for `model` (which must have parts covering
// varen_muscle_parts() and muscle_labels). Decoder rows follow the reference's vertex order
// (varen_muscle_vertex_lists).
MuscleDeformer read_varen_muscle_deformer(const std::string& pth_path, const BodyModel& model);

// I_i for i = 0 .. max(labels): list(set(concatenated part vertices) & set(where(labels == i)))
// in CPython's order (cpython_set_order.h). `parts` must hold every name of varen_muscle_parts().
std::vector<std::vector<int>> varen_muscle_vertex_lists(const std::map<std::string, std::vector<int>>& parts,
                                                        const Eigen::VectorXi& muscle_labels,
                                                        const std::string& source);

}  // namespace varen::model
