// SPDX-License-Identifier: MIT
// curio-ask's web front (docs/ask.md): the page, the API over the session and the dataset's
// images, on a local HTTP server (apps/ask/ask_tool.hpp).
#include "ask_tool.hpp"

#include <strings.h>

#include <algorithm>
#include <atomic>
#include <cctype>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <limits>
#include <map>
#include <mutex>

#include <curio/engine/config/tool.hpp>
#include <curio/errors.hpp>
#include <curio/io/bounded_read.hpp>

#include "ask_page.hpp"

// Last: through <resolv.h> it defines the macro _res, a parameter name inside Eigen.
#include <httplib.h>

namespace curio::ask_tool {
namespace {
namespace fs = std::filesystem;

void reply_json(httplib::Response& res, int status, const ojson& body) {
  res.status = status;
  res.set_header("Cache-Control", "no-store");
  res.set_content(body.dump(), "application/json");
}

void reply_error(httplib::Response& res, int status, const std::string& message) {
  reply_json(res, status, {{"error", message}});
}

const char* mime_type(const std::string& file) {
  std::string ext = fs::path(file).extension().string();
  for (char& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  if (ext == ".png") return "image/png";
  if (ext == ".jpg" || ext == ".jpeg") return "image/jpeg";
  if (ext == ".gif") return "image/gif";
  if (ext == ".bmp") return "image/bmp";
  if (ext == ".webp") return "image/webp";
  return "application/octet-stream";
}

/// Equal strings, in time that does not depend on where they differ.
bool same_secret(const std::string& given, const std::string& expected) {
  if (expected.empty() || given.size() != expected.size()) return false;
  unsigned char diff = 0;
  for (size_t i = 0; i < given.size(); ++i)
    diff |= static_cast<unsigned char>(given[i] ^ expected[i]);
  return diff == 0;
}

/// A Host header that names this machine: localhost, 127.0.0.1 or [::1], then at most an
/// optional ":PORT" of 1 to 5 digits. Nothing looser: "127.0.0.1:1@evil.com" or
/// "localhost:evil" begin like a local name but are not one.
bool names_this_machine(const std::string& host) {
  for (const std::string name : {"localhost", "127.0.0.1", "[::1]"}) {
    if (host.size() < name.size() || strncasecmp(host.c_str(), name.c_str(), name.size()) != 0)
      continue;
    const std::string port = host.substr(name.size());
    if (port.empty()) return true;
    return port[0] == ':' && port.size() >= 2 && port.size() <= 6 &&
           std::all_of(port.begin() + 1, port.end(), [](char c) { return c >= '0' && c <= '9'; });
  }
  return false;
}

constexpr size_t kMaxBody = 64 * 1024;  ///< the largest request body read

/// Answers a request whose body is not to be read, from its headers alone (true). A body
/// must say how long it is: httplib (0.11) bounds only a Content-Length body by
/// set_payload_max_length (and reads an oversized one to the end to discard it), but reads
/// a chunked one, or inflates a compressed one, whole. A body refused here is never read,
/// and with one request per connection never taken for a next request either.
bool refuse_body(const httplib::Request& req, httplib::Response& res) {
  if (req.has_header("Transfer-Encoding")) {
    reply_error(res, 411, "send the body with a Content-Length (no Transfer-Encoding)");
  } else if (req.has_header("Content-Encoding")) {
    reply_error(res, 415, "a compressed body (Content-Encoding) is not accepted");
  } else if (req.get_header_value_count("Content-Length") > 1) {
    reply_error(res, 400, "more than one Content-Length header");
  } else if (std::strtoull(req.get_header_value("Content-Length").c_str(), nullptr, 10) >
             kMaxBody) {
    reply_error(res, 413, "the body is larger than " + std::to_string(kMaxBody / 1024) + " KiB");
  } else {
    return false;
  }
  return true;
}

/// `text` as one URL query value: every byte but A-Z a-z 0-9 - . _ ~ as %XX, so a token
/// with '&', ' ' or '#' in it survives the printed address (httplib decodes it back).
std::string percent_encoded(const std::string& text) {
  static const char* hex = "0123456789ABCDEF";
  std::string out;
  for (const char ch : text) {
    const unsigned char c = static_cast<unsigned char>(ch);
    if (std::isalnum(c) || c == '-' || c == '.' || c == '_' || c == '~') {
      out += ch;
    } else {
      out += '%';
      out += hex[c >> 4];
      out += hex[c & 15];
    }
  }
  return out;
}

/// A whole number >= 0 that fits an int under `key`, as the ids of /api/state are.
std::optional<int> id_field(const nlohmann::json& body, const char* key) {
  if (!body.contains(key) || !body[key].is_number_unsigned()) return std::nullopt;
  const uint64_t v = body[key].get<uint64_t>();
  if (v > static_cast<uint64_t>(std::numeric_limits<int>::max())) return std::nullopt;
  return static_cast<int>(v);
}

std::atomic<httplib::Server*> g_server{nullptr};  // the running front's, for stop_web_front

/// The web front end of one dialog (docs/ask.md): the page, the API over the session, and
/// the dataset's images, one request at a time changing or reading the session.
class WebFront {
 public:
  WebFront(Dialog& d, const Options& opt) : d_(d), opt_(opt), done_shown_(d.session().done()) {
    for (size_t i = 0; i < d.data.scenes.size(); ++i)
      images_[d.data.scenes[i].image_filename] = d.data.view.images[i].image_path;
    set_limits();
    server_.set_pre_routing_handler(
        [this](const httplib::Request& req, httplib::Response& res) { return guard(req, res); });
    route_reads();
    route_changes();
    route_errors();
  }

  /// Binds, prints the address, and serves until stopped (SIGINT, SIGTERM).
  int run() {
    int port = opt_.port;
    if (port == 0) {
      port = server_.bind_to_any_port(opt_.host);
      if (port < 0) throw curio::Error("cannot listen on " + opt_.host + " (any port)");
    } else if (!server_.bind_to_port(opt_.host, port)) {
      throw curio::Error("cannot listen on " + opt_.host + ":" + std::to_string(port) +
                         " (in use? pass another --port, or --port 0 for a free one)");
    }
    const std::string shown_host = opt_.host.find(':') != std::string::npos && opt_.host[0] != '['
                                       ? "[" + opt_.host + "]"
                                       : opt_.host;
    std::printf("curio-ask: open http://%s:%d/%s\n", shown_host.c_str(), port,
                opt_.token.empty() ? "" : ("?token=" + percent_encoded(opt_.token)).c_str());
    std::fflush(stdout);
    g_server = &server_;
    server_.listen_after_bind();
    g_server = nullptr;
    std::fprintf(stderr, "curio-ask: stopped; every reply is in %s\n", opt_.session.c_str());
    return 0;
  }

 private:
  using Handled = httplib::Server::HandlerResponse;

  void set_limits() {
    server_.set_payload_max_length(kMaxBody);
    // One request per connection: httplib keeps a connection open after a response even when
    // the request's body was refused unread, and would then parse that body as requests. The
    // page loses a millisecond a request by reconnecting.
    server_.set_keep_alive_max_count(1);
    // A connection that sends nothing, or half a request, holds a worker until a timeout: the
    // defaults (5 s each, 8 workers) let twenty idle connections stall the page for 20 s. A
    // request comes whole within milliseconds from a browser, and the pool is larger than
    // the connections a browser opens, so a stray or hostile few cannot take every worker.
    server_.set_keep_alive_timeout(1);  // for the first request of a connection too
    server_.set_read_timeout(2, 0);
    server_.set_write_timeout(5, 0);
    server_.new_task_queue = [] { return new httplib::ThreadPool(64); };
  }

  /// Before any route: the body rules, then the token, or without one this machine only.
  Handled guard(const httplib::Request& req, httplib::Response& res) const {
    if (refuse_body(req, res)) return Handled::Handled;
    if (!opt_.token.empty()) {
      const std::string auth = req.get_header_value("Authorization");
      const bool ok = same_secret(auth, "Bearer " + opt_.token) ||
                      same_secret(req.get_param_value("token"), opt_.token);
      if (!ok) {
        res.set_header("WWW-Authenticate", "Bearer");
        reply_error(res, 401, "missing or wrong token (send Authorization: Bearer T or ?token=T)");
        return Handled::Handled;
      }
    } else if (req.get_header_value_count("Host") != 1 ||
               !names_this_machine(req.get_header_value("Host"))) {
      // Without a token only this machine may talk to us, and a web page must not reach us
      // through a DNS name that resolves to 127.0.0.1 (DNS rebinding). One Host header only:
      // with two, a proxy and httplib could each read another.
      reply_error(res, 403,
                  req.get_header_value_count("Host") > 1
                      ? "more than one Host header"
                      : "the Host header must name this machine: localhost, 127.0.0.1 "
                        "or [::1], with an optional :PORT");
      return Handled::Handled;
    }
    return Handled::Unhandled;
  }

  ojson state() const {
    ojson j = d_.session().state_json();
    j["labels_file"] =
        (d_.export_always || d_.session().done()) ? ojson(d_.labels_file) : ojson(nullptr);
    j["end"] = d_.session().done() ? end_summary(d_, opt_) : ojson(nullptr);
    return j;
  }

  /// A change: checked, saved, applied, labels exported. 4xx when the request is wrong for
  /// the session, 500 when saving failed (nothing changed) or a plug-in failed (the server
  /// stops changing anything; a restart resumes from the file).
  void change(httplib::Response& res, const std::function<void()>& apply) {
    std::lock_guard<std::mutex> lock(mutex_);
    if (!broken_.empty()) return reply_error(res, 500, broken_);
    try {
      apply();
    } catch (const curio::AskRequestError& e) {
      return reply_error(res, e.kind() == curio::AskRequestError::bad_reply ? 400 : 409, e.what());
    } catch (const curio::PluginError& e) {
      broken_ = std::string("stopped after a plug-in error: ") + e.what() +
                "; restart curio-ask to resume from the session file";
      return reply_error(res, 500, broken_);
    } catch (const std::exception& e) {
      return reply_error(res, 500, std::string("nothing was changed: ") + e.what());
    }
    const bool was_done = done_shown_;
    done_shown_ = d_.session().done();
    try {
      d_.export_labels();
    } catch (const std::exception& e) {
      return reply_error(
          res, 500,
          std::string("the reply is saved, but the labels file could not be written: ") + e.what());
    }
    // Once, in the terminal that started the server: the page may be closed already.
    if (done_shown_ && !was_done) print_end(end_summary(d_, opt_), true);
    reply_json(res, 200, state());
  }

  /// POST bodies must be JSON: besides catching mistakes, a cross-site page cannot send
  /// application/json without a CORS preflight, which this server never grants.
  static bool json_body(const httplib::Request& req, httplib::Response& res, nlohmann::json& out) {
    if (req.get_header_value("Content-Type").rfind("application/json", 0) != 0) {
      reply_error(res, 415, "expected Content-Type: application/json");
      return false;
    }
    out = nlohmann::json::parse(req.body.empty() ? "{}" : req.body, nullptr, false);
    if (out.is_discarded() || !out.is_object()) {
      reply_error(res, 400, "the body is not a JSON object");
      return false;
    }
    return true;
  }

  /// The page, the state, the labels and the images: nothing here changes the session.
  void route_reads() {
    server_.Get("/", [](const httplib::Request&, httplib::Response& res) {
      res.set_header("Cache-Control", "no-store");
      res.set_header("Content-Security-Policy",
                     "default-src 'self'; script-src 'unsafe-inline'; style-src 'unsafe-inline'; "
                     "img-src 'self'; connect-src 'self'");
      res.set_content(curio_ask::kPage, "text/html; charset=utf-8");
    });
    server_.Get("/api/state", [this](const httplib::Request&, httplib::Response& res) {
      std::lock_guard<std::mutex> lock(mutex_);
      reply_json(res, 200, state());
    });
    server_.Get("/api/labels", [this](const httplib::Request&, httplib::Response& res) {
      std::lock_guard<std::mutex> lock(mutex_);
      reply_json(res, 200, d_.session().labels_json(true));
    });
    server_.Get(R"(/image/(.*))", [this](const httplib::Request& req, httplib::Response& res) {
      serve_image(req.matches[1], res);
    });
  }

  void serve_image(const std::string& name, httplib::Response& res) const {
    // Only the dataset's own images, by their plain names: never a path.
    if (name.find('/') != std::string::npos || name.find('\\') != std::string::npos ||
        name.find("..") != std::string::npos)
      return reply_error(res, 400, "an image name is a plain file name");
    const auto it = images_.find(name);
    if (it == images_.end())
      return reply_error(res, 404,
                         "no image named " + curio::quoted_excerpt(name) + " in the dataset");
    std::string bytes;
    try {
      bytes = curio::read_regular_file(it->second, curio::kMaxImageBytes, "image", "an image file");
    } catch (const std::exception& e) {
      return reply_error(res, 404, e.what());
    }
    res.set_header("Cache-Control", "private, max-age=3600");
    res.set_content(bytes, mime_type(name));
  }

  /// Each change names what it acts on (the question, the image it leaves), so a request a
  /// browser or proxy resends is refused (409) instead of answering the next question or
  /// skipping the next image.
  void route_changes() {
    server_.Post("/api/answer", [this](const httplib::Request& req, httplib::Response& res) {
      nlohmann::json body;
      if (!json_body(req, res, body)) return;
      const std::optional<int> id = id_field(body, "question_id");
      if (!id || !body.contains("answer") || !body["answer"].is_string())
        return reply_error(res, 400,
                           "expected {\"question_id\": ID, \"answer\": CHOICE}: ID the "
                           "question.id of GET /api/state, CHOICE a string");
      const std::string reply = body["answer"];
      change(res, [&] { d_.session().answer(*id, reply); });
    });
    server_.Post("/api/next", [this](const httplib::Request& req, httplib::Response& res) {
      nlohmann::json body;
      if (!json_body(req, res, body)) return;
      const std::optional<int> image = id_field(body, "image");
      if (!image)
        return reply_error(res, 400,
                           "expected {\"image\": N}: N the image_index of GET /api/state, "
                           "the image to leave");
      change(res, [&] { d_.session().next_image(*image); });
    });
    // A label names its image, like "next image": one resent after the person moved on is
    // refused instead of landing on the next image's object of that number.
    server_.Post("/api/label", [this](const httplib::Request& req, httplib::Response& res) {
      nlohmann::json body;
      if (!json_body(req, res, body)) return;
      const std::optional<int> image = id_field(body, "image");
      const std::optional<int> object = id_field(body, "object");
      if (!image || !object || !body.contains("concept") || !body["concept"].is_string() ||
          !body.contains("state") || !body["state"].is_string())
        return reply_error(res, 400,
                           "expected {\"image\": N, \"object\": K, \"concept\": C, \"state\": S}: "
                           "N the image_index of GET /api/state, K an object of its beliefs, "
                           "C and S strings of its schema");
      const std::string concept_name = body["concept"], state = body["state"];
      change(res, [&] { d_.session().label(*image, *object, concept_name, state); });
    });
    // Undo names the reply it takes back, the last one of all (undo_id, the question of an
    // answer, or undo_label, a label, of GET /api/state): a resent undo is refused instead of
    // taking back the reply before it.
    server_.Post("/api/undo", [this](const httplib::Request& req, httplib::Response& res) {
      nlohmann::json body;
      if (!json_body(req, res, body)) return;
      const std::optional<int> question = id_field(body, "question_id");
      const std::optional<int> label = id_field(body, "label_id");
      if (question.has_value() == label.has_value())
        return reply_error(res, 400,
                           "expected {\"question_id\": ID} (ID the undo_id of GET /api/state, "
                           "the question whose answer to take back) or {\"label_id\": ID} "
                           "(its undo_label, the label to take back)");
      const curio::ReplyId last{label.has_value(), label ? *label : *question};
      change(res, [&] { d_.undo(last); });
    });
  }

  /// Routing errors (404, 413, malformed requests) and exceptions get a JSON body too.
  void route_errors() {
    server_.set_error_handler(
        httplib::Server::HandlerWithResponse([](const httplib::Request&, httplib::Response& res) {
          if (!res.body.empty()) return Handled::Unhandled;
          reply_error(res, res.status, res.status == 404 ? "not found" : "bad request");
          return Handled::Handled;
        }));
    server_.set_exception_handler(
        [](const httplib::Request&, httplib::Response& res, std::exception_ptr ep) {
          std::string what = "internal error";
          try {
            if (ep) std::rethrow_exception(ep);
          } catch (const std::exception& e) {
            what = e.what();
          } catch (...) {}
          reply_error(res, 500, what);
        });
  }

  Dialog& d_;
  const Options& opt_;
  std::mutex mutex_;    // one request at a time changes or reads the session
  std::string broken_;  // set when a plug-in failed half-way through a change
  bool done_shown_;     // the end was printed (or the session began done)
  std::map<std::string, std::string> images_;  // the only files /image/ serves
  httplib::Server server_;
};

}  // namespace

int run_web(Dialog& d, const Options& opt) { return WebFront(d, opt).run(); }

bool stop_web_front() {
  httplib::Server* s = g_server.load();
  if (s) s->stop();
  return s != nullptr;
}

}  // namespace curio::ask_tool
