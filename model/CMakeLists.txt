# The body model (model/): types, forward evaluation and Jacobians, the muscle deformer, the
# point-cloud type. Its file readers and writers are the library of model/io/, its triangle-mesh
# queries that of model/spatial/.
varen_module(varen_model
  PUBLIC_DEPS Eigen3::Eigen nlohmann_json::nlohmann_json
  PRIVATE_DEPS Threads::Threads)
add_subdirectory(io)
add_subdirectory(spatial)
