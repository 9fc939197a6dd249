# Spatial queries against triangle meshes (closest points, distances, ray and segment hits),
# shared by the cleaning, the registration and the tools. CGAL stays private to this library: its
# compile options (-frounding-math) and headers reach neither the model nor the users.
varen_module(varen_model_spatial
  PUBLIC_DEPS Eigen3::Eigen
  PRIVATE_DEPS varen_model CGAL::CGAL)
