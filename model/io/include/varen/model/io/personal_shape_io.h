#pragma once
// A personal shape on disk (model/personal_shape.h): personal_shape.npy, <f8 of shape (V, 3),
// the rest-pose displacements in metres in the model's vertex order, C order, in the model's own
// frame (the frame of its file; model_frame.h), like parameters.

#include <Eigen/Core>
#include <string>

#include "varen/model/body_model.h"

namespace varen::model {

// Writes `displacements` (canonical frame, as in memory) of `model` atomically. Throws varen::Error naming `path` when it cannot be written.
void write_personal_shape(const std::string& path, const Eigen::MatrixX3d& displacements, const BodyModel& model);

// Reads the displacements for `model`, into the canonical frame. Throws varen::Error naming `path` when the file is missing
// or not a .npy, or the array is not numeric of shape (V, 3) with the model's V, or holds a NaN or
// infinite value.
Eigen::MatrixX3d read_personal_shape(const std::string& path, const BodyModel& model);

}  // namespace varen::model
