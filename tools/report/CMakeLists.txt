# The self-contained HTML report of a run (`varen report`).
varen_module(varen_report
  PUBLIC_DEPS varen_evaluation varen_render varen_batch varen_cleaning varen_model_io varen_model)
