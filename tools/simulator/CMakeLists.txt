# The capture simulator: scanner rig, handler figure and lead rope, floor, noise and holes,
# motions, and whole simulated datasets with their ground truth.
varen_module(varen_simulator
  PUBLIC_DEPS varen_geometry varen_registration varen_model_io varen_model
  PRIVATE_DEPS Threads::Threads)
