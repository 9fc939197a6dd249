#include "varen/tools/webview/scene_viewer_script.h"

namespace varen::embedded {
extern const char* const scene_viewer_js;
}  // namespace varen::embedded

namespace varen::tools {

const std::string& scene_viewer_script() {
  static const std::string script(embedded::scene_viewer_js);
  return script;
}

}  // namespace varen::tools
