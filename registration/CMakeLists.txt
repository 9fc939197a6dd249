varen_module(varen_registration
  PUBLIC_DEPS varen_cleaning varen_model
  PRIVATE_DEPS Ceres::ceres CGAL::CGAL)
