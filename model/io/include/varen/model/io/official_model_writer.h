#pragma once
// Writing body models in the layouts their authors publish (FORMATS.md, "Official model files"),
// so that a model the toolkit made or learned can be used by the public Python code, and read
// back by load_model (official_model.h):
//
//   save_varen_download   a folder holding VAREN.pkl (the SMPL-family pickle) and varen.pth (the
//                         muscle deformer checkpoint), as the official VAREN download;
//   save_smpl_pickle      one SMPL-family pickle without a muscle deformer (hSMAL-like).
//
// The pickle is protocol 2 as Python 2 wrote it (pickle_writer.h, Python2Numpy dialect): a dict of
// v_template (V, 3) f8, f (F, 3) i4, J_regressor as scipy.sparse.csc_matrix (J, V) f8,
// kintree_table (2, J) i8 (parents, the root's -1), J (J, 3) f8 (the template's regressed joints),
// weights (V, J) f8 dense, posedirs (V, 3, 9(J-1)) f8 when the model has pose blend shapes,
// shapedirs (V, 3, B) f8, parts {joint name: joint index}, part2vertices {part name: i8 ids} and
// muscle_labels (V,) i8 when the model has them. The checkpoint (torch_checkpoint_writer.h) is
// {"Bm": {"<i>.0.weight": D_i (3 n_i, P)} for every muscle with vertices,
//  "betas_muscle_predictor": {"muscledef.weight": W_m (M, P), "A": A (M, P)}}, float64 tensors, so
// nothing is rounded (torch's load_state_dict converts them to its modules' float32).
//
// Not carried by these layouts (the official files have no key for them): the model's name (a
// reader names the folder "VAREN" and a pickle after its file stem), landmarks, fixed vertices,
// the low-resolution prefix and its faces.

#include <string>

#include "varen/model/body_model.h"
#include "varen/model/io/pickle_value.h"

namespace varen::model {

// The muscle deformer of `model` as varen.pth must hold it: vertex lists in the order a reader
// derives from the model's parts and muscle labels (varen_muscle_vertex_lists, CPython's set
// order), each decoder's rows permuted to follow them, so the deformation is unchanged. `target`
// (the output path) prefixes errors. Throws varen::Error when the layout cannot express the
// deformer: the model has no muscle deformer or no muscle_labels, lacks a part of
// varen_muscle_parts(), its labels name another number of muscles (max label + 1) than the
// deformer has, or a muscle's vertices are not exactly the vertices labelled with it on those
// parts (the error names the muscle and one such vertex).
MuscleDeformer varen_reference_order(const BodyModel& model, const std::string& target);

// The dict VAREN.pkl / an SMPL-family pickle holds for `model` (keys above).
PickleValuePtr smpl_pickle_dict(const BodyModel& model);

// The object varen.pth holds for `muscles` (already in reference order; see above).
PickleValuePtr varen_checkpoint_dict(const MuscleDeformer& muscles);

// Both writers write the model in its own frame (rotated back by BodyModel::own_to_canonical,
// model_frame.h), which the official files have no key for; a model in the canonical frame is
// written as it is.
//
// Writes `model` as the VAREN download folder `directory` (VAREN.pkl + varen.pth), atomically as
// one folder (write_directory_atomically: an existing folder is replaced only when it holds
// nothing but those two files). Throws varen::Error naming the folder when varen_reference_order
// refuses the model, when `directory` is a file or a folder holding other files, or on I/O failure.
void save_varen_download(const BodyModel& model, const std::string& directory);

// Writes `model` as one SMPL-family pickle at `path` (extension .pkl, so load_model reads it back),
// atomically. Throws varen::Error naming the path for another extension, for a model with a muscle
// deformer (one pickle cannot hold it; save_varen_download keeps it in varen.pth), or on I/O failure.
void save_smpl_pickle(const BodyModel& model, const std::string& path);

}  // namespace varen::model
