#pragma once
// The JavaScript of VarenSceneViewer (tools/webview/web/scene_viewer.js): a WebGL 1 view of a
// point cloud, a per-vertex-coloured mesh and markers, with orbit and zoom, and a screen-space
// pick of the point under the cursor. Pages embed or serve it; it loads nothing else.

#include <string>

namespace varen::tools {

const std::string& scene_viewer_script();

}  // namespace varen::tools
