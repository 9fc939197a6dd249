# Accuracy of a run's registrations against their scans and the ground truth (`varen eval`).
varen_module(varen_evaluation
  PUBLIC_DEPS varen_batch varen_registration varen_cleaning varen_model_io varen_model
  PRIVATE_DEPS Threads::Threads)
