# Learning a model from the registrations of a `varen register` run: the shape space of the
# prototypes and the pose-dependent deformers (muscles, SMPL pose blend shapes) of the tracked
# frames, and their comparison on held-out frames. It reads the run's output tree (tools/batch),
# the limb-scaling directions of the builder (tools/builder) and measures with the evaluation's
# distances (tools/evaluation).
varen_module(varen_learning
  PUBLIC_DEPS varen_evaluation varen_batch varen_builder varen_cleaning varen_model_io varen_model
  PRIVATE_DEPS Threads::Threads)
