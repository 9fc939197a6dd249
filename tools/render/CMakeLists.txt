# The software renderer: rasterised meshes and point splats, heat-map colours, PNG files.
varen_module(varen_render
  PUBLIC_DEPS varen_model_io varen_model
  PRIVATE_DEPS ZLIB::ZLIB Threads::Threads)
