# Learning a model from the registrations of a `varen register` run: the shape space of the
# prototypes and the pose-dependent deformers (muscles, SMPL pose blend shapes) of the tracked
# frames. It reads the run's output tree (tools/batch) and the limb-scaling directions of the
# builder (tools/builder).
varen_module(varen_learning
  PUBLIC_DEPS varen_batch varen_builder varen_model_io varen_model
  PRIVATE_DEPS Threads::Threads)
