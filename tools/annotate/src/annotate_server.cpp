#include "varen/tools/annotate/annotate_server.h"

#include <cstdio>
#include <random>

#include "varen/model/error.h"
#include "varen/model/io/json_config.h"
#include "varen/tools/webview/scene_viewer_script.h"
// After Eigen: httplib.h brings in <resolv.h>, whose `_res` macro breaks Eigen's parameter names.
#include <httplib.h>

namespace varen::embedded {
extern const char* const annotate_html;
extern const char* const annotate_js;
}  // namespace varen::embedded

namespace varen::tools {
namespace {

using nlohmann::json;

std::string random_token() {
  std::random_device device;
  std::string token;
  for (int i = 0; i < 4; ++i) {
    char word[9];
    std::snprintf(word, sizeof(word), "%08x", static_cast<unsigned>(device()));
    token += word;
  }
  return token;
}

// Compares in time independent of where the texts differ, so the token cannot be guessed a
// character at a time from response times.
bool same_token(const std::string& given, const std::string& token) {
  if (given.size() != token.size()) return false;
  unsigned char difference = 0;
  for (size_t i = 0; i < token.size(); ++i) difference |= static_cast<unsigned char>(given[i] ^ token[i]);
  return difference == 0;
}

void send_error(httplib::Response& response, int status, const std::string& message) {
  response.status = status;
  response.set_content(json{{"error", message}}.dump(), "application/json");
}

}  // namespace

struct AnnotateServer::Impl {
  AnnotationSession& session;
  std::string token;
  httplib::Server server;
  int port = -1;

  explicit Impl(AnnotationSession& s) : session(s) {}

  // The item named by the request's `scan` parameter, or a 403 (a path outside the annotated
  // scans) / 400 (none given) already written into `response`.
  std::optional<size_t> requested_item(const httplib::Request& request, httplib::Response& response) const {
    if (!request.has_param("scan")) {
      send_error(response, 400, "missing parameter 'scan'");
      return std::nullopt;
    }
    const std::string path = request.get_param_value("scan");
    const std::optional<size_t> item = session.find_item(path);
    if (!item) send_error(response, 403, path + ": not one of the annotated scans");
    return item;
  }

  void add_routes() {
    server.set_pre_routing_handler([this](const httplib::Request& request, httplib::Response& response) {
      if (request.has_param("token") && same_token(request.get_param_value("token"), token))
        return httplib::Server::HandlerResponse::Unhandled;
      send_error(response, 403, "missing or wrong token: use the URL `varen annotate` printed");
      return httplib::Server::HandlerResponse::Handled;
    });
    server.Get("/", [](const httplib::Request&, httplib::Response& response) {
      response.set_content(embedded::annotate_html, "text/html; charset=utf-8");
    });
    server.Get("/scene_viewer.js", [](const httplib::Request&, httplib::Response& response) {
      response.set_content(scene_viewer_script(), "text/javascript; charset=utf-8");
    });
    server.Get("/annotate.js", [](const httplib::Request&, httplib::Response& response) {
      response.set_content(embedded::annotate_js, "text/javascript; charset=utf-8");
    });
    server.Get("/api/session", [this](const httplib::Request&, httplib::Response& response) {
      try {
        response.set_content(session.describe().dump(), "application/json");
      } catch (const Error& error) {
        send_error(response, 409, error.what());
      }
    });
    server.Get("/api/scan", [this](const httplib::Request& request, httplib::Response& response) {
      if (const std::optional<size_t> item = requested_item(request, response))
        response.set_content(session.scan_bytes(*item), "application/octet-stream");
    });
    server.Get("/api/mesh", [this](const httplib::Request& request, httplib::Response& response) {
      const std::optional<size_t> item = requested_item(request, response);
      if (!item) return;
      const std::string bytes = session.mesh_bytes(*item);
      if (bytes.empty()) return send_error(response, 404, request.get_param_value("scan") + ": no registration mesh");
      response.set_content(bytes, "application/octet-stream");
    });
    server.Post("/api/landmarks", [this](const httplib::Request& request, httplib::Response& response) {
      const std::optional<size_t> item = requested_item(request, response);
      if (!item) return;
      try {
        const json body = model::parse_json(request.body, "request body");
        const std::string written = session.save(*item, body);
        response.set_content(json{{"written", written}}.dump(), "application/json");
      } catch (const Error& error) {
        send_error(response, 400, error.what());
      }
    });
    // Anything else (another path or method) gets the same JSON error shape.
    server.set_error_handler([](const httplib::Request& request, httplib::Response& response) {
      if (response.body.empty())
        send_error(response, response.status, request.method + " " + request.path + ": not served");
    });
  }
};

AnnotateServer::AnnotateServer(AnnotationSession& session, const AnnotateServerOptions& options)
    : impl_(std::make_unique<Impl>(session)) {
  impl_->token = options.token.empty() ? random_token() : options.token;
  impl_->add_routes();
  const char* const host = "127.0.0.1";
  if (options.port == 0) {
    impl_->port = impl_->server.bind_to_any_port(host);
  } else if (impl_->server.bind_to_port(host, options.port)) {
    impl_->port = options.port;
  }
  if (impl_->port <= 0)
    throw Error("annotate: cannot listen on " + std::string(host) + ":" + std::to_string(options.port));
}

AnnotateServer::~AnnotateServer() = default;

int AnnotateServer::port() const { return impl_->port; }

const std::string& AnnotateServer::token() const { return impl_->token; }

std::string AnnotateServer::url() const {
  return "http://127.0.0.1:" + std::to_string(impl_->port) + "/?token=" + impl_->token;
}

void AnnotateServer::run() {
  if (!impl_->server.listen_after_bind()) throw Error("annotate: the server's socket failed");
}

void AnnotateServer::stop() { impl_->server.stop(); }

}  // namespace varen::tools
