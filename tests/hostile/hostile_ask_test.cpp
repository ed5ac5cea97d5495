// SPDX-License-Identifier: MIT
// Hostile requests and files for curio-ask: replies and moves sent twice, bodies that do not
// say how long they are, idle connections, Host headers that only look local, tokens that
// need escaping, outputs that are inputs, session files that are not files. Each is refused
// (a 4xx, or a located one-line error and exit 1) and changes nothing.
#include <sys/socket.h>
#include <sys/stat.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "hostile/hostile_support.hpp"
#include "support/ask_client.hpp"

namespace {
namespace fs = std::filesystem;
using curio::testing::AskProcess;
using curio::testing::http;
using curio::testing::Http;
using curio::testing::kJson;
using curio::testing::q;
using curio::testing::read_text;
using nlohmann::json;

class HostileAsk : public ::testing::Test {
 protected:
  // One dataset for the suite: the 30 real renders, imported once.
  static void SetUpTestSuite() {
    root_ = fs::temp_directory_path() / ("curio_hostile_ask_" + std::to_string(::getpid()));
    fs::remove_all(root_);
    fs::create_directories(root_);
    ::setenv("CURIO_CACHE_DIR", (root_ / "cache").c_str(), 1);
    const fs::path real = fs::path(CURIO_TEST_DATA_DIR) / "clevr-real";
    const auto r =
        curio::testing::run_tool("curio-data",
                                 "import-clevr --scenes " + q(real / "scenes.json") + " --images " +
                                     q(real / "images") + " --out " + q(data()),
                                 root_);
    ASSERT_EQ(r.code, 0) << r.out;
  }
  static void TearDownTestSuite() { fs::remove_all(root_); }
  void SetUp() override {
    if (!fs::exists(curio::testing::ask_binary()))
      GTEST_SKIP() << "curio-ask was not built (cpp-httplib missing when CMake ran)";
    dir_ = root_ / ::testing::UnitTest::GetInstance()->current_test_info()->name();
    fs::create_directories(dir_);
  }
  static fs::path data() { return root_ / "clevr"; }
  const fs::path& dir() const { return dir_; }
  /// The blind visual system: nothing here needs learning, and it starts at once.
  std::vector<std::string> args(const fs::path& session) const {
    return {"--data", data().string(), "--schema",       "clevr",  "--vision",
            "blind",  "--session",     session.string(), "--port", "0"};
  }
  static json state(int port) { return http(port, "GET", "/api/state").parsed(); }

  static fs::path root_;
  fs::path dir_;
};
fs::path HostileAsk::root_;

double seconds_since(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

// A reply or a move that is sent twice (a double click, a retry after a lost response) is
// applied once: the copy names a question or an image that is no longer current.
TEST_F(HostileAsk, AReplyOrANextSentTwiceIsAppliedOnce) {
  const fs::path session = dir() / "session.json";
  auto server = std::make_unique<AskProcess>(args(session), dir(), "first");
  ASSERT_TRUE(server->ready()) << server->output();
  int port = server->port();
  const json first = state(port);
  ASSERT_TRUE(first["question"].is_object()) << first.dump();
  EXPECT_EQ(first["question"]["id"], 0);
  const int id = 0;
  const std::string reply = first["question"]["choices"][0];
  const std::string body = json{{"question_id", id}, {"answer", reply}}.dump();

  const Http once = http(port, "POST", "/api/answer", body, kJson);
  ASSERT_EQ(once.status, 200) << once.body;
  const json answered = once.parsed();
  EXPECT_EQ(answered["last"]["id"], id);
  EXPECT_EQ(answered["answers"], 1);
  ASSERT_TRUE(answered["question"].is_object());
  EXPECT_EQ(answered["question"]["id"], id + 1);
  const std::string file = read_text(session);

  auto expect_unchanged = [&](const Http& r, int status, const std::string& what) {
    EXPECT_EQ(r.status, status) << what << ": " << r.body;
    EXPECT_TRUE(r.parsed().contains("error")) << what << ": " << r.body;
    EXPECT_EQ(read_text(session), file) << what;
    EXPECT_EQ(state(port), answered) << what;
  };
  expect_unchanged(http(port, "POST", "/api/answer", body, kJson), 409, "the same reply again");
  expect_unchanged(http(port, "POST", "/api/answer",
                        json{{"question_id", id + 5}, {"answer", reply}}.dump(), kJson),
                   409, "a reply to a question not asked yet");
  const Http no_id = http(port, "POST", "/api/answer", json{{"answer", reply}}.dump(), kJson);
  expect_unchanged(no_id, 400, "a reply without question_id");
  EXPECT_NE(no_id.parsed().value("error", "").find("question_id"), std::string::npos) << no_id.body;
  EXPECT_EQ(json::parse(file)["answers"].size(), 1u);

  // Leaving image 0 twice moves one image on; the copy is refused.
  const Http next = http(port, "POST", "/api/next", R"({"image": 0})", kJson);
  ASSERT_EQ(next.status, 200) << next.body;
  const json moved = next.parsed();
  EXPECT_EQ(moved["image_index"], 1);
  const std::string moved_file = read_text(session);
  for (const std::string& copy : {std::string(R"({"image": 0})"), std::string(R"({"image": 2})")}) {
    const Http again = http(port, "POST", "/api/next", copy, kJson);
    EXPECT_EQ(again.status, 409) << copy << ": " << again.body;
    EXPECT_EQ(read_text(session), moved_file) << copy;
    EXPECT_EQ(state(port), moved) << copy;
  }
  const Http no_image = http(port, "POST", "/api/next", "{}", kJson);
  EXPECT_EQ(no_image.status, 400) << no_image.body;
  EXPECT_NE(no_image.parsed().value("error", "").find("image"), std::string::npos) << no_image.body;
  EXPECT_EQ(read_text(session), moved_file);

  // The ids are counted, not stored: a restart numbers the questions as before (the file
  // format is unchanged), and the pending one is answered by its id.
  EXPECT_EQ(server->stop(), 0) << server->output();
  EXPECT_FALSE(json::parse(moved_file)["answers"][0].contains("question_id"));
  server = std::make_unique<AskProcess>(args(session), dir(), "second");
  ASSERT_TRUE(server->ready()) << server->output();
  port = server->port();
  EXPECT_EQ(state(port), moved);
  const json pending = moved["question"];
  ASSERT_TRUE(pending.is_object());
  EXPECT_EQ(pending["id"], id + 2);  // question 1, on image 0, was passed by the move
  const Http after =
      http(port, "POST", "/api/answer",
           json{{"question_id", pending["id"]}, {"answer", pending["choices"][0]}}.dump(), kJson);
  EXPECT_EQ(after.status, 200) << after.body;
}

// A body must say how long it is. httplib applies the 64 KiB limit to Content-Length only:
// a chunked or compressed body was read (or inflated) whole, and the error quoted it back.
TEST_F(HostileAsk, BodiesWithoutALengthAreRefusedUnreadAndNeverQuoted) {
  const fs::path session = dir() / "session.json";
  AskProcess server(args(session), dir(), "server");
  ASSERT_TRUE(server.ready()) << server.output();
  const int port = server.port();
  const json before = state(port);
  const std::string file = read_text(session);
  const std::string head =
      "POST /api/answer HTTP/1.1\r\nHost: 127.0.0.1\r\n"
      "Content-Type: application/json\r\n";
  const std::string big = std::string(4 << 20, 'x');  // 4 MiB
  auto expect_refused = [&](const Http& r, int status, double seconds, const std::string& what) {
    EXPECT_EQ(r.status, status) << what << ": " << r.body.substr(0, 200);
    EXPECT_LT(r.body.size(), 1000u) << what << ": the response quotes the body";
    EXPECT_LT(seconds, 5.0) << what;
    EXPECT_EQ(read_text(session), file) << what;
    EXPECT_EQ(state(port), before) << what;
  };
  auto timed = [&](const std::string& request) {
    const auto start = std::chrono::steady_clock::now();
    const Http r = curio::testing::http_raw(port, request);
    return std::make_pair(r, seconds_since(start));
  };

  // 4 MiB in 64 KiB chunks: refused from the headers, before any chunk is read.
  std::string chunked = head + "Transfer-Encoding: chunked\r\n\r\n";
  const std::string payload = R"({"question_id": 0, "answer": ")" + big + R"("})";
  for (size_t at = 0; at < payload.size(); at += 65536) {
    const std::string piece = payload.substr(at, 65536);
    char size[16];
    std::snprintf(size, sizeof size, "%zx\r\n", piece.size());
    chunked += size + piece + "\r\n";
  }
  chunked += "0\r\n\r\n";
  const auto [c, c_seconds] = timed(chunked);
  expect_refused(c, 411, c_seconds, "a chunked body");

  // The same reply, gzip-compressed to a few KiB: refused before it is inflated.
  std::ofstream(dir() / "reply.json", std::ios::binary) << payload;
  ASSERT_EQ(std::system(
                ("gzip -9 -c " + q(dir() / "reply.json") + " > " + q(dir() / "reply.gz")).c_str()),
            0);
  const std::string gz = read_text(dir() / "reply.gz");
  ASSERT_LT(gz.size(), 64u * 1024);
  const auto [z, z_seconds] =
      timed(head + "Content-Encoding: gzip\r\nContent-Length: " + std::to_string(gz.size()) +
            "\r\n\r\n" + gz);
  expect_refused(z, 415, z_seconds, "a gzip body");

  // Over the limit by its Content-Length: refused at once, not read to the end to discard.
  const auto [o, o_seconds] =
      timed(head + "Content-Length: 1000000000000\r\n\r\n" + payload.substr(0, 1 << 20));
  expect_refused(o, 413, o_seconds, "a body of 1 TB announced");
  EXPECT_LT(o_seconds, 2.0);
  const std::string good =
      json{{"question_id", 0}, {"answer", before["question"]["choices"][0]}}.dump();
  expect_refused(
      http(port, "POST", "/api/answer", good,
           {"Content-Type: application/json", "Content-Length: " + std::to_string(good.size())}),
      400, 0, "two Content-Length headers");

  // Within the limit, a reply that is not a choice is named, not quoted whole.
  const std::string long_reply =
      R"({"question_id": 0, "answer": ")" + std::string(60000, 'y') + R"("})";
  const auto [l, l_seconds] = timed(head + "Content-Length: " + std::to_string(long_reply.size()) +
                                    "\r\nConnection: close\r\n\r\n" + long_reply);
  expect_refused(l, 400, l_seconds, "a long reply");
  EXPECT_NE(l.parsed().value("error", "").find("yyyy"), std::string::npos) << l.body;
}

// Without --token only this machine may talk to curio-ask, by a name that cannot be an
// attacker's DNS name for 127.0.0.1. The Host check took the text before the first ':' and
// the first of two Host headers.
TEST_F(HostileAsk, AHostHeaderMustNameThisMachineExactly) {
  AskProcess server(args(dir() / "session.json"), dir(), "server");
  ASSERT_TRUE(server.ready()) << server.output();
  const int port = server.port();
  const std::string p = std::to_string(port);
  for (const std::string& host :
       std::vector<std::string>{"localhost", "localhost:" + p, "127.0.0.1", "127.0.0.1:" + p,
                                "[::1]", "[::1]:" + p, "LocalHost:80"})
    EXPECT_EQ(http(port, "GET", "/api/state", "", {"Host: " + host}).status, 200) << host;
  for (const std::string& host : std::vector<std::string>{
           "127.0.0.1:1@evil.com", "localhost:evil", "localhost:", "localhost:123456",
           "localhost.evil.com", "127.0.0.1.nip.io", "evil.com", "evil.com:" + p, "[::1]x",
           "[::1]:80:80", "127.0.0.1:80/", "localhost:8080 evil", ""}) {
    const Http r = http(port, "GET", "/api/state", "", {"Host: " + host});
    EXPECT_EQ(r.status, 403) << "Host: " << host;
    EXPECT_TRUE(r.parsed().contains("error")) << host << ": " << r.body;
  }
  const std::vector<std::vector<std::string>> twice = {{"Host: localhost", "Host: evil.com"},
                                                       {"Host: evil.com", "Host: localhost"},
                                                       {"Host: localhost", "Host: localhost"}};
  for (const auto& two : twice)
    EXPECT_EQ(http(port, "GET", "/api/state", "", two).status, 403) << two[0] << ", " << two[1];
  EXPECT_EQ(
      curio::testing::http_raw(port, "GET /api/state HTTP/1.1\r\nConnection: close\r\n\r\n").status,
      403)
      << "no Host header";
  // Nothing refused reached the session.
  EXPECT_EQ(json::parse(read_text(dir() / "session.json"))["answers"].size(), 0u);
}

// The address printed at start is the one a person pastes: a token with URL syntax in it
// (&, space, #) must be percent-encoded there, and that address must let them in.
TEST_F(HostileAsk, TheTokenIsEncodedInThePrintedAddress) {
  std::vector<std::string> a = args(dir() / "session.json");
  a.insert(a.end(), {"--token", "a&b #c+d%"});
  AskProcess server(a, dir(), "server");
  ASSERT_TRUE(server.ready()) << server.output();
  const int port = server.port();
  const std::string out = server.stdout_text();
  const std::string query = "?token=a%26b%20%23c%2Bd%25";
  const std::string address = "http://127.0.0.1:" + std::to_string(port) + "/" + query;
  EXPECT_NE(out.find("curio-ask: open " + address + "\n"), std::string::npos) << out;
  // The printed address as it is: what follows host and port is the request target.
  const size_t at = out.find("open http://");
  ASSERT_NE(at, std::string::npos) << out;
  const std::string printed = out.substr(at + 12, out.find('\n', at) - at - 12);
  const std::string target = printed.substr(printed.find('/'));
  EXPECT_EQ(http(port, "GET", target).status, 200) << target;
  EXPECT_EQ(http(port, "GET", "/api/state" + query).status, 200);
  EXPECT_EQ(http(port, "GET", "/api/state", "", {"Authorization: Bearer a&b #c+d%"}).status, 200);
  EXPECT_EQ(http(port, "GET", "/api/state?token=a%26b").status, 401);
}

/// Every file under `dir` with its bytes and every name in it (links included).
std::map<std::string, std::string> tree(const fs::path& dir) {
  std::map<std::string, std::string> files = curio::testing::snapshot(dir);
  for (const auto& e : fs::recursive_directory_iterator(dir)) files.emplace(e.path().string(), "");
  return files;
}

// An output never overwrites an input: --export-labels (or the labels file beside the
// session) and --session are refused, before anything is written, when they are the
// session file, a file of the dataset or the schema, however they are spelt or linked.
TEST_F(HostileAsk, AnOutputThatIsAnInputIsRefusedBeforeAnyWrite) {
  // A copy of the dataset, with a file of its own beside scenes.json, and a session with
  // one reply.
  const fs::path work = dir() / "work", d = work / "data", session = work / "session.json";
  fs::create_directories(work);
  fs::copy(data(), d, fs::copy_options::recursive);
  std::ofstream(d / "images" / "notes.labels.json") << "{}";
  fs::copy_file(fs::path(CURIO_TEST_SOURCE_DIR) / "experiments/schemas/clevr.yaml",
                work / "schema.yaml");
  std::vector<std::string> a = args(session);
  a[1] = d.string();
  {
    AskProcess server(a, dir(), "first");
    ASSERT_TRUE(server.ready()) << server.output();
    const json st = state(server.port());
    ASSERT_EQ(http(server.port(), "POST", "/api/answer",
                   json{{"question_id", 0}, {"answer", st["question"]["choices"][0]}}.dump(), kJson)
                  .status,
              200);
  }
  fs::create_symlink(session, work / "link.json");
  fs::create_hard_link(d / "scenes.json", work / "hard.json");
  const std::string image =
      (d / "images" / fs::directory_iterator(d / "images")->path().filename()).string();
  const auto before = tree(work);

  struct Case {
    std::vector<std::string> args;
    std::string output, input;  // the two paths the error must name
  };
  const std::string sp = session.string();
  auto with = [&](std::vector<std::string> extra, const std::string& session_path = "",
                  const std::string& schema = "") {
    std::vector<std::string> v = a;
    if (!session_path.empty()) v[7] = session_path;
    if (!schema.empty()) v[3] = schema;
    v.insert(v.end(), extra.begin(), extra.end());
    return v;
  };
  const std::string dotted = (work / "." / "data" / ".." / "session.json").string();
  const std::string unmade = (work / "new" / ".." / "session.json").string();
  const std::vector<Case> cases = {
      {with({"--export-labels", sp}), sp, sp},
      {with({"--export-labels", dotted}), dotted, sp},
      {with({"--export-labels", unmade}), unmade, sp},  // new/ would be made, then ../
      {with({"--export-labels", (work / "link.json").string()}), (work / "link.json").string(), sp},
      {with({"--export-labels", (d / "scenes.json").string()}), (d / "scenes.json").string(),
       "scenes.json"},
      {with({"--export-labels", (work / "hard.json").string()}), (work / "hard.json").string(),
       "scenes.json"},
      {with({"--export-labels", image}), image, image},
      {with({"--export-labels", (work / "schema.yaml").string()}, "",
            (work / "schema.yaml").string()),
       (work / "schema.yaml").string(), (work / "schema.yaml").string()},
      // The default labels file, <session>.labels.json, is a file of the dataset.
      {with({}, (d / "images" / "notes.json").string()),
       (d / "images" / "notes.labels.json").string(),
       (d / "images" / "notes.labels.json").string()},
      {with({"--export-labels", (d / ".curio-owner").string()}), (d / ".curio-owner").string(),
       ".curio-owner"},
      {with({}, (d / "scenes.json").string()), (d / "scenes.json").string(),
       (d / "scenes.json").string()},
  };
  for (const Case& c : cases) {
    std::string line;
    for (const auto& arg : c.args) line += " " + q(arg);
    // --tty from /dev/null: a run that is wrongly let through ends at once.
    const auto r =
        curio::testing::run_tool("curio-ask", line.substr(1) + " --tty </dev/null", root_);
    EXPECT_EQ(r.code, 1) << line << "\n" << r.out;
    EXPECT_EQ(std::count(r.out.begin(), r.out.end(), '\n'), 1) << r.out;
    EXPECT_NE(r.out.find(", an input of curio-ask; writing it would overwrite"), std::string::npos)
        << r.out;
    EXPECT_NE(r.out.find("(" + c.output + ")"), std::string::npos) << r.out;
    EXPECT_NE(r.out.find(c.input), std::string::npos) << r.out;
    EXPECT_EQ(tree(work), before) << line << "\n" << r.out;
  }
  // A session and labels kept beside the dataset's files are curio-ask's own: they resume.
  AskProcess inside(
      with({"--export-labels", (d / "mine.labels.json").string()}, (d / "mine.json").string()),
      dir(), "inside");
  ASSERT_TRUE(inside.ready()) << inside.output();
  EXPECT_EQ(inside.stop(), 0);
  AskProcess again(
      with({"--export-labels", (d / "mine.labels.json").string()}, (d / "mine.json").string()),
      dir(), "again");
  EXPECT_TRUE(again.ready()) << again.output();
}

// curio-ask reads only regular files of a sane size. A directory as the session file was
// "not valid JSON", and a named pipe blocked the tool for ever; so did a pipe in place of
// scenes.json or an image. Each is now a one-line error naming the path, at once.
TEST_F(HostileAsk, FilesThatAreNotRegularAreRefusedAtOnce) {
  const fs::path work = dir() / "work", d = work / "data";
  fs::create_directories(work / "folder.json");
  ASSERT_EQ(::mkfifo((work / "pipe.json").c_str(), 0644), 0);
  { std::ofstream(work / "huge.json"); }
  fs::resize_file(work / "huge.json", (64u << 20) + 1);  // sparse: no disk is used
  fs::copy(data(), d, fs::copy_options::recursive);

  struct Case {
    std::string data, session, expected;
  };
  const std::string image =
      (d / "images" / fs::directory_iterator(d / "images")->path().filename()).string();
  const std::vector<Case> cases = {
      {data().string(), (work / "folder.json").string(),
       "session '" + (work / "folder.json").string() + "' is a directory, not a session file"},
      {data().string(), (work / "pipe.json").string(),
       "session '" + (work / "pipe.json").string() +
           "' is a named pipe (FIFO), not a session file"},
      {data().string(), "/dev/null", "session '/dev/null' is a device, not a session file"},
      {data().string(), (work / "huge.json").string(),
       "session '" + (work / "huge.json").string() + "' is larger than 64 MiB, not a session file"},
      {d.string(), (work / "s1.json").string(),
       "dataset file '" + (d / "scenes.json").string() +
           "' is a named pipe (FIFO), not a scenes.json file"},
      {d.string(), (work / "s2.json").string(),
       "image '" + image + "' is a named pipe (FIFO), not an image file"},
  };
  for (size_t i = 0; i < cases.size(); ++i) {
    const Case& c = cases[i];
    // The dataset's scenes.json, then one of its images, becomes a pipe.
    if (i == 4) {
      fs::rename(d / "scenes.json", work / "scenes.json");
      ASSERT_EQ(::mkfifo((d / "scenes.json").c_str(), 0644), 0);
    }
    if (i == 5) {
      fs::remove(d / "scenes.json");
      fs::rename(work / "scenes.json", d / "scenes.json");
      fs::remove(image);
      ASSERT_EQ(::mkfifo(image.c_str(), 0644), 0);
    }
    const auto before = tree(work);
    const auto start = std::chrono::steady_clock::now();
    // The default vision reads every image at start; `timeout`: the old tool never ended.
    const auto r = curio::testing::run_command(
        "timeout 20 " + q(curio::testing::ask_binary()) + " --data " + q(c.data) +
            " --schema clevr --session " + q(c.session) + " --port 0",
        root_ / ".io");
    EXPECT_LT(seconds_since(start), 10.0) << c.session;
    EXPECT_EQ(r.exit_code, 1) << c.session << ": " << r.all();
    EXPECT_EQ(r.out, "") << c.session;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
    EXPECT_NE(r.err.find(c.expected), std::string::npos) << r.err;
    if (i < 5) {  // refused before the lock file is made
      EXPECT_EQ(tree(work), before) << c.session << ": something was written";
    }
  }
}

/// Connections that connect and then send nothing, or half a request and then nothing.
std::vector<int> idle_connections(int port, int n) {
  std::vector<int> fds;
  for (int i = 0; i < n; ++i) {
    const int fd = curio::testing::connect_to(port);
    if (fd < 0) continue;
    const std::string half = "GET /api/state HTTP/1.1\r\nHost: 127.0.0.1\r\n";
    if (i % 2) ::send(fd, half.data(), half.size(), MSG_NOSIGNAL);
    fds.push_back(fd);
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(300));  // accepted, each on a worker
  return fds;
}

// Twenty idle connections held every worker of httplib's pool (8) for its 5 s timeouts, and
// stalled the page for 20 s. Short timeouts and a pool larger than a browser's connections
// keep it answering; the server closes the idle ones and still stops at once.
TEST_F(HostileAsk, IdleConnectionsDoNotStallTheServer) {
  AskProcess server(args(dir() / "session.json"), dir(), "server");
  ASSERT_TRUE(server.ready()) << server.output();
  const int port = server.port();

  std::vector<int> idle = idle_connections(port, 20);
  ASSERT_EQ(idle.size(), 20u);
  auto start = std::chrono::steady_clock::now();
  const Http r = http(port, "GET", "/api/state");
  EXPECT_EQ(r.status, 200);
  EXPECT_LT(seconds_since(start), 2.0) << "GET /api/state behind 20 idle connections";

  // The server ends each idle connection itself, within its read or keep-alive timeout.
  start = std::chrono::steady_clock::now();
  for (const int fd : idle) {
    char buf[4096];
    while (::recv(fd, buf, sizeof buf, 0) > 0) {}
    ::close(fd);
  }
  EXPECT_LT(seconds_since(start), 5.0) << "the idle connections were not closed by the server";

  idle = idle_connections(port, 20);
  start = std::chrono::steady_clock::now();
  EXPECT_EQ(server.stop(), 0) << server.output();
  EXPECT_LT(seconds_since(start), 4.0) << "SIGTERM with 20 idle connections open";
  for (const int fd : idle) ::close(fd);
}

}  // namespace

namespace {
// One session reached by two names is one session: the lock is the real file's, so a second
// curio-ask through a symlink is refused while the first runs (before, each name had its own
// lock and one person's answers overwrote the other's).
TEST_F(HostileAsk, ASessionThroughASymlinkIsTheSameSession) {
  const fs::path session = dir() / "real.json", link = dir() / "link.json";
  fs::create_symlink(session, link);
  auto server = std::make_unique<AskProcess>(args(session), dir(), "first");
  ASSERT_TRUE(server->ready()) << server->output();
  std::vector<std::string> second = args(link);
  second.push_back("--tty");
  std::string command = curio::testing::ask_binary();
  for (const auto& a : second) command += " " + q(a);
  const auto r = curio::testing::run_command(command + " </dev/null", dir() / ".second");
  EXPECT_EQ(r.exit_code, 1) << r.all();
  EXPECT_NE(r.all().find("is in use by another curio-ask"), std::string::npos) << r.all();
  server.reset();
  EXPECT_TRUE(fs::is_symlink(link)) << "the link stays a link";
}
}  // namespace
