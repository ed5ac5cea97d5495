// SPDX-License-Identifier: MIT
// Driving curio-ask from tests: the tool as a background process (its port read from the
// address it prints) and a tiny HTTP/1.1 client, one request per connection, that sends
// exactly the bytes it is given, so that tests can also send what no browser would.
#pragma once

#include <arpa/inet.h>
#include <fcntl.h>
#include <netinet/in.h>
#include <signal.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <regex>
#include <string>
#include <thread>
#include <vector>

#include <nlohmann/json.hpp>

#include "support/tool_runner.hpp"

namespace curio::testing {

inline const std::string& ask_binary() {
  static const std::string path = std::string(CURIO_TEST_BIN_DIR) + "/curio-ask";
  return path;
}

struct Http {
  int status = 0;  ///< 0: no HTTP response (refused, reset, or cut off)
  std::string body;
  nlohmann::json parsed() const { return nlohmann::json::parse(body, nullptr, false); }
};

/// A connected TCP socket to ip:port with a receive timeout, or -1.
inline int connect_to(int port, const std::string& ip = "127.0.0.1", int timeout_s = 60) {
  const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  if (fd < 0) return -1;
  timeval tv{timeout_s, 0};
  ::setsockopt(fd, SOL_SOCKET, SO_RCVTIMEO, &tv, sizeof tv);
  ::setsockopt(fd, SOL_SOCKET, SO_SNDTIMEO, &tv, sizeof tv);  // a server that stops reading
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_port = htons(static_cast<uint16_t>(port));
  ::inet_pton(AF_INET, ip.c_str(), &addr.sin_addr);
  if (::connect(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr) != 0) {
    ::close(fd);
    return -1;
  }
  return fd;
}

/// Sends `bytes` (stops at the first failed send) and reads until the server closes.
inline Http exchange(int fd, const std::string& bytes) {
  Http out;
  for (size_t sent = 0; sent < bytes.size();) {
    const ssize_t n = ::send(fd, bytes.data() + sent, bytes.size() - sent, MSG_NOSIGNAL);
    if (n <= 0) break;
    sent += static_cast<size_t>(n);
  }
  std::string raw;
  char buf[65536];
  for (ssize_t n; (n = ::recv(fd, buf, sizeof buf, 0)) > 0;)
    raw.append(buf, static_cast<size_t>(n));
  ::close(fd);
  const size_t head = raw.find("\r\n\r\n");
  if (raw.rfind("HTTP/1.1 ", 0) != 0 || head == std::string::npos) return out;
  out.status = std::stoi(raw.substr(9, 3));
  out.body = raw.substr(head + 4);
  return out;
}

/// One request as given, byte for byte (request line, headers and body).
inline Http http_raw(int port, const std::string& request, const std::string& ip = "127.0.0.1") {
  const int fd = connect_to(port, ip);
  return fd < 0 ? Http{} : exchange(fd, request);
}

/// One request with `Connection: close`, a Host header naming ip:port unless `headers`
/// has one, and a Content-Length for POST.
inline Http http(int port, const std::string& method, const std::string& target,
                 const std::string& body = "", const std::vector<std::string>& headers = {},
                 const std::string& ip = "127.0.0.1") {
  bool has_host = false;
  for (const auto& h : headers) has_host = has_host || h.rfind("Host:", 0) == 0;
  std::string req = method + " " + target + " HTTP/1.1\r\nConnection: close\r\n";
  if (!has_host) req += "Host: " + ip + ":" + std::to_string(port) + "\r\n";
  for (const auto& h : headers) req += h + "\r\n";
  if (method == "POST") req += "Content-Length: " + std::to_string(body.size()) + "\r\n";
  req += "\r\n" + body;
  return http_raw(port, req, ip);
}

inline const std::vector<std::string> kJson = {"Content-Type: application/json"};

/// curio-ask in the background, its output in files; the port is read from its first line.
class AskProcess {
 public:
  AskProcess(const std::vector<std::string>& args, const std::filesystem::path& dir,
             const std::string& tag)
      : out_(dir / (tag + ".out")), err_(dir / (tag + ".err")) {
    const std::string& bin = ask_binary();
    pid_ = ::fork();
    if (pid_ == 0) {
      const int o = ::open(out_.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
      const int e = ::open(err_.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
      const int in = ::open("/dev/null", O_RDONLY);
      ::dup2(o, 1);
      ::dup2(e, 2);
      ::dup2(in, 0);
      std::vector<char*> argv{const_cast<char*>(bin.c_str())};
      for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
      argv.push_back(nullptr);
      ::execv(bin.c_str(), argv.data());
      ::_exit(127);
    }
  }
  ~AskProcess() { stop(); }
  AskProcess(const AskProcess&) = delete;
  AskProcess& operator=(const AskProcess&) = delete;

  /// Waits for "curio-ask: open http://HOST:PORT/"; false when the tool exited instead.
  bool ready() {
    const std::regex line(R"(open http://[^ ]*:([0-9]+)/)");
    for (int i = 0; i < 1200; ++i) {
      std::smatch m;
      const std::string text = read_text(out_);
      if (std::regex_search(text, m, line)) {
        port_ = std::stoi(m[1]);
        return true;
      }
      if (exited()) return false;
      std::this_thread::sleep_for(std::chrono::milliseconds(100));
    }
    return false;
  }
  /// True once the process has ended (its exit code is then in exit_code()).
  bool exited() {
    int status = 0;
    if (pid_ > 0 && ::waitpid(pid_, &status, WNOHANG) == pid_) {
      pid_ = -1;
      exit_code_ = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    }
    return pid_ < 0;
  }
  int exit_code() const { return exit_code_; }
  int port() const { return port_; }
  /// What it printed, and how it ended if it did (127: it could not be started).
  std::string output() const {
    return read_text(out_) + read_text(err_) +
           (exit_code_ >= 0 ? "[exit code " + std::to_string(exit_code_) + "]" : "");
  }
  std::string stdout_text() const { return read_text(out_); }
  /// SIGTERM, as a person's Ctrl-C would be; returns the exit code.
  int stop() {
    if (pid_ > 0) {
      ::kill(pid_, SIGTERM);
      int status = 0;
      ::waitpid(pid_, &status, 0);
      exit_code_ = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
      pid_ = -1;
    }
    return exit_code_;
  }

 private:
  std::filesystem::path out_, err_;
  pid_t pid_ = -1;
  int port_ = 0;
  int exit_code_ = -1;
};

}  // namespace curio::testing
