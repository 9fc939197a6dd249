varen_module(varen_model
  PUBLIC_DEPS Eigen3::Eigen nlohmann_json::nlohmann_json
  PRIVATE_DEPS ZLIB::ZLIB OpenMeshCore OpenMeshTools Threads::Threads)
