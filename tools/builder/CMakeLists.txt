# The default horse model from its recipe: rig, skin, skinning weights, muscles, shape space.
varen_module(varen_builder
  PUBLIC_DEPS varen_geometry varen_model_io varen_model
  PRIVATE_DEPS varen_model_spatial Ceres::ceres CGAL::CGAL Threads::Threads)
