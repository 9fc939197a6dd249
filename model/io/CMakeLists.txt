# Model and mesh files: the restricted pickle reader, zip, npz/npy, torch checkpoints, PLY/OBJ/OFF
# meshes, params JSON, the toolkit's model archive and the default-model lookup.
varen_module(varen_model_io
  PUBLIC_DEPS varen_model
  PRIVATE_DEPS ZLIB::ZLIB OpenMeshCore OpenMeshTools Threads::Threads)
