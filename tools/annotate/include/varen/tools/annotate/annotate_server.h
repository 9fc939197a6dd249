#pragma once
// The local web server of `varen annotate` (cpp-httplib): bound to 127.0.0.1 only, every request
// must carry the session's random token (`?token=...`), else 403. It serves nothing but
//   GET  /                      the annotation page (annotate.html)
//   GET  /scene_viewer.js       the WebGL viewer (tools/webview)
//   GET  /annotate.js           the page's script
//   GET  /api/session           AnnotationSession::describe()
//   GET  /api/scan?scan=PATH    the points of an annotated scan (float32, the scan's units)
//   GET  /api/mesh?scan=PATH    its registration mesh (AnnotationSession::mesh_bytes), 404 without one
//   POST /api/landmarks?scan=PATH   body: the landmark JSON; AnnotationSession::save
// A PATH that is not one of the annotated scans is refused with 403. Every error is a JSON body
// {"error": "<one line>"} with a 4xx status, which the page shows.

#include <memory>
#include <string>

#include "varen/tools/annotate/annotation_session.h"

namespace varen::tools {

struct AnnotateServerOptions {
  int port = 0;       // TCP port on 127.0.0.1; 0 picks a free one.
  std::string token;  // Empty: 32 random hex digits from std::random_device.
};

class AnnotateServer {
 public:
  // Binds the port. Throws varen::Error when it cannot (in use, no permission). `session` must
  // outlive the server.
  AnnotateServer(AnnotationSession& session, const AnnotateServerOptions& options = {});
  ~AnnotateServer();
  AnnotateServer(const AnnotateServer&) = delete;
  AnnotateServer& operator=(const AnnotateServer&) = delete;

  int port() const;
  const std::string& token() const;
  // http://127.0.0.1:<port>/?token=<token>
  std::string url() const;

  // Answers requests until stop() is called from another thread. Throws varen::Error when the
  // listening socket fails.
  void run();
  void stop();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace varen::tools
