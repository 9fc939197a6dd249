# What the toolkit's browser pages share: the WebGL scene viewer (web/scene_viewer.js, compiled in)
# and the little-endian arrays the pages read their points and meshes from.
varen_module(varen_webview PUBLIC_DEPS varen_model)
varen_embed_text(varen_webview scene_viewer_js ${CMAKE_CURRENT_SOURCE_DIR}/web/scene_viewer.js)
