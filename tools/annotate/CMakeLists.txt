# `varen annotate`: the local annotation server, its page (web/), the scans of a session and the
# flagged frames of a run to annotate.
varen_module(varen_annotate
  PUBLIC_DEPS varen_registration varen_model_io varen_model
  PRIVATE_DEPS varen_webview varen_cleaning PkgConfig::CPP_HTTPLIB Threads::Threads)
varen_embed_text(varen_annotate annotate_html ${CMAKE_CURRENT_SOURCE_DIR}/web/annotate.html)
varen_embed_text(varen_annotate annotate_js ${CMAKE_CURRENT_SOURCE_DIR}/web/annotate.js)
