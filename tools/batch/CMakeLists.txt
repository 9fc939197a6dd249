# The batch driver of `varen register`: dataset layout, shards, per-item outputs, resume,
# the training export and the reader of a run's output tree.
varen_module(varen_batch
  PUBLIC_DEPS varen_registration varen_cleaning varen_model_io varen_model
  PRIVATE_DEPS varen_model_spatial ZLIB::ZLIB Threads::Threads)
