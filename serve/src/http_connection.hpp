#pragma once

// One plain HTTP connection of the server: the page's files, /metrics, or the upgrade to a
// WebSocket. Included by server.cpp only.

#include "server_impl.hpp"
#include "websocket_connection.hpp"

namespace mrs::serve {

inline const char* mime_type(const std::filesystem::path& p) {
  const auto ext = p.extension().string();
  if (ext == ".html") return "text/html; charset=utf-8";
  if (ext == ".js" || ext == ".mjs") return "text/javascript; charset=utf-8";
  if (ext == ".css") return "text/css; charset=utf-8";
  if (ext == ".json" || ext == ".map") return "application/json";
  if (ext == ".png") return "image/png";
  if (ext == ".svg") return "image/svg+xml";
  if (ext == ".stl" || ext == ".STL") return "model/stl";
  if (ext == ".dae" || ext == ".DAE") return "model/vnd.collada+xml";
  return "application/octet-stream";
}

/// The file a request path names under the web root, or nothing: "/" is index.html, /app/...
/// the page's modules, /vendor/three/... three.js as npm installed it. Nothing else, and no
/// path with "..", a backslash or a character outside [A-Za-z0-9._/-].
inline std::optional<std::filesystem::path> file_for(const std::filesystem::path& root,
                                                     std::string_view path) {
  if (path == "/" || path == "/index.html") return root / "index.html";
  for (char c : path) {
    if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '.' || c == '_' || c == '/' ||
          c == '-'))
      return std::nullopt;
  }
  if (path.find("..") != std::string_view::npos || path.find("//") != std::string_view::npos ||
      path.find("/.") != std::string_view::npos)
    return std::nullopt;
  constexpr std::string_view kApp = "/app/";
  constexpr std::string_view kThree = "/vendor/three/";
  if (path.starts_with(kApp)) return root / "app" / std::string(path.substr(kApp.size()));
  if (path.starts_with(kThree)) {
    const auto rest = path.substr(kThree.size());
    if (!rest.starts_with("build/") && !rest.starts_with("examples/jsm/")) return std::nullopt;
    return root / "node_modules" / "three" / std::string(rest);
  }
  return std::nullopt;
}

/// A plain HTTP connection: files of the page, /metrics, or the upgrade to a WebSocket.
class Server::Impl::HttpConnection : public std::enable_shared_from_this<HttpConnection> {
 public:
  HttpConnection(Impl& server, tcp::socket socket) : s_(server), stream_(std::move(socket)) {
    ++s_.http_connections;
  }
  ~HttpConnection() { --s_.http_connections; }
  HttpConnection(const HttpConnection&) = delete;
  HttpConnection& operator=(const HttpConnection&) = delete;

  void read() {
    parser_.emplace();
    parser_->header_limit(16 * 1024);
    parser_->body_limit(std::uint64_t{16} * 1024);
    stream_.expires_after(std::chrono::seconds(30));
    http::async_read(
        stream_, buffer_, *parser_,
        [self = shared_from_this()](beast::error_code ec, std::size_t) { self->on_read(ec); });
  }

 private:
  void on_read(beast::error_code ec) {
    if (ec == http::error::end_of_stream) {
      beast::error_code ignored;
      stream_.socket().shutdown(tcp::socket::shutdown_send, ignored);
      return;
    }
    if (ec) {
      if (ec != beast::error::timeout && ec != asio::error::operation_aborted) {
        ++s_.counts.http_bad;
        respond(http::status::bad_request, "text/plain", "bad request: " + ec.message() + "\n",
                false);
      }
      return;
    }
    ++s_.counts.http_requests;
    auto req = parser_->release();
    head_ = req.method() == http::verb::head;
    if (!host_allowed(req[http::field::host])) {
      ++s_.counts.http_bad;
      return respond(http::status::forbidden, "text/plain",
                     "forbidden: this server answers to its own address only\n", false);
    }
    const std::string target(req.target());
    const std::string path = target.substr(0, target.find('?'));
    if (websocket::is_upgrade(req)) {
      if (path != "/ws") return not_found(req.keep_alive());
      // A page from another site must not drive the cell from the operator's browser.
      const auto origin = req[http::field::origin];
      if (!origin.empty()) {
        const std::string o(origin);
        const auto scheme = o.find("://");
        if (scheme == std::string::npos ||
            !beast::iequals(o.substr(scheme + 3), req[http::field::host])) {
          ++s_.counts.http_bad;
          return respond(http::status::forbidden, "text/plain",
                         "forbidden: the page's origin is not this server\n", false);
        }
      }
      const std::string token = query_param(target, "token");
      const bool can_act = !s_.options.token.empty() && !token.empty() &&
                           equal_in_constant_time(token, s_.options.token);
      // Watchers may not take the slots kept for operators.
      const std::size_t limit = can_act ? s_.options.max_connections
                                        : s_.options.max_connections -
                                              std::min(kOperatorSlots, s_.options.max_connections);
      if (s_.stopping || s_.connections.size() >= limit) {
        ++s_.counts.connections_refused;
        return respond(http::status::service_unavailable, "text/plain", "too many connections\n",
                       false);
      }
      const auto id = s_.next_connection++;
      auto c = std::make_shared<Connection>(s_, id, std::move(stream_), can_act);
      s_.connections.emplace(id, c);
      ++s_.counts.connections_total;
      ++s_.counts.connections_open;
      c->start(std::move(req));
      return;
    }
    if (req.method() != http::verb::get && req.method() != http::verb::head) {
      ++s_.counts.http_bad;
      return respond(http::status::method_not_allowed, "text/plain", "GET only\n",
                     req.keep_alive());
    }
    if (path == "/metrics") {
      return respond(http::status::ok, "text/plain; version=0.0.4",
                     metrics_text(Server::counters_of(s_)), req.keep_alive());
    }
    if (path == "/favicon.ico")
      return respond(http::status::no_content, "text/plain", "", req.keep_alive());
    serve_file(path, req.keep_alive());
  }

  /// A file of the page, or one of the scenario's meshes (a robot's URDF visuals, `/files/`:
  /// under its folder only), or a 404.
  void serve_file(std::string_view path, bool keep_alive) {
    constexpr std::string_view kFiles = "/files/";
    const auto file = path.starts_with(kFiles)
                          ? session::scenario_file(s_.scenario, path.substr(kFiles.size()))
                          : file_for(s_.web_root, path);
    if (!file) return not_found(keep_alive);
    std::error_code fec;
    if (!std::filesystem::is_regular_file(*file, fec)) return not_found(keep_alive);
    std::ifstream in(*file, std::ios::binary);
    if (!in) return not_found(keep_alive);
    std::ostringstream body;
    body << in.rdbuf();
    respond(http::status::ok, mime_type(*file), body.str(), keep_alive);
  }

  void not_found(bool keep_alive) {
    ++s_.counts.http_not_found;
    respond(http::status::not_found, "text/plain", "not found\n", keep_alive);
  }

  /// Whether a request's Host is this server: on a loopback address, only loopback names (a
  /// page whose name was rebound to 127.0.0.1 must not read the cell); elsewhere, any.
  [[nodiscard]] bool host_allowed(beast::string_view host) const {
    if (!is_loopback(s_.options.host)) return true;
    std::string h(host);
    if (!h.empty() && h.front() == '[') {
      h = h.substr(1, h.find(']') == std::string::npos ? std::string::npos : h.find(']') - 1);
    } else if (const auto colon = h.find(':'); colon != std::string::npos) {
      h = h.substr(0, colon);
    }
    return beast::iequals(h, "localhost") || is_loopback(h);
  }

  void respond(http::status status, const char* type, std::string body, bool keep_alive) {
    const bool head = head_;
    auto res = std::make_shared<http::response<http::string_body>>(status, 11);
    res->set(http::field::server, "mrs");
    res->set(http::field::content_type, type);
    res->set(http::field::cache_control, "no-store");
    res->set("X-Content-Type-Options", "nosniff");
    res->keep_alive(keep_alive);
    const auto size = body.size();
    if (!head) res->body() = std::move(body);
    res->content_length(size);
    stream_.expires_after(std::chrono::seconds(30));
    http::async_write(stream_, *res,
                      [self = shared_from_this(), res](beast::error_code ec, std::size_t) {
                        if (ec) return;
                        if (!res->keep_alive()) {
                          beast::error_code ignored;
                          self->stream_.socket().shutdown(tcp::socket::shutdown_send, ignored);
                          return;
                        }
                        self->read();
                      });
  }

  Impl& s_;
  beast::tcp_stream stream_;
  beast::flat_buffer buffer_;
  std::optional<http::request_parser<http::string_body>> parser_;
  bool head_ = false;  // the request being answered is a HEAD
};

}  // namespace mrs::serve
