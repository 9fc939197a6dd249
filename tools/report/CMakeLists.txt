# The self-contained HTML report of a run (`varen report`), with the 3D views' script (web/).
varen_module(varen_report
  PUBLIC_DEPS varen_learning varen_evaluation varen_render varen_batch varen_cleaning varen_model_io varen_model
  PRIVATE_DEPS varen_webview)
varen_embed_text(varen_report frame_view_js ${CMAKE_CURRENT_SOURCE_DIR}/web/frame_view.js)
