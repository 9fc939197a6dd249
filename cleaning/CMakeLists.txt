varen_module(varen_cleaning
  PUBLIC_DEPS varen_model_io varen_model
  PRIVATE_DEPS varen_model_spatial ${PCL_LIBRARIES}
  PRIVATE_SYSTEM_INCLUDES ${PCL_INCLUDE_DIRS})
