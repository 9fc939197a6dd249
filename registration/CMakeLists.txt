# FLANN (the k-d tree of the mesh-to-scan correspondences) comes with PCL's package config.
varen_module(varen_registration
  PUBLIC_DEPS varen_model_io varen_model
  PRIVATE_DEPS varen_model_spatial Ceres::ceres CGAL::CGAL FLANN::FLANN)
