# Generic triangle-mesh pieces shared by the builder and the simulator: capsules, midpoint
# subdivision, topology checks, a scene of triangles and first-hit ray casting.
varen_module(varen_geometry
  PUBLIC_DEPS varen_model
  PRIVATE_DEPS varen_model_spatial CGAL::CGAL)
