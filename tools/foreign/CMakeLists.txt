# Horses the default model did not make, for judging registration on data no model parameter can
# reproduce: randomised anatomy, a skin and skeleton of their own, gaits, and datasets in the batch
# layout scanned by the capture simulator (`varen synth dataset --foreign`).
varen_module(varen_foreign
  PUBLIC_DEPS varen_simulator varen_builder varen_geometry varen_registration varen_model_io varen_model
  PRIVATE_DEPS Threads::Threads)
