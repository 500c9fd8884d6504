// The operator socket server against a fake backend: every command, bad input, several clients,
// the events stream, the socket file's life (mode, stale, live) and the peer check.
#include <catch2/catch.hpp>

#include <grp.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/un.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstring>
#include <filesystem>
#include <iostream>
#include <nlohmann/json.hpp>

#include "core/common/error.h"
#include "daemon/operator/operator_client.h"
#include "daemon/operator/operator_server.h"
#include "tests/daemon/fake_backend.h"
#include "tests/daemon/temp_dir.h"

using namespace pelletcell::daemon;
using pelletcell::daemon::test::FakeBackend;
using pelletcell::daemon::test::TempDir;
using nlohmann::json;

namespace {

struct Fixture {
  TempDir dir;
  FakeBackend backend;
  std::string path = dir.file("op.sock");
  OperatorServer server{backend, OperatorServerSettings{path, std::nullopt}};
  Fixture() { server.start(); }
};

json result(const Reply& reply) {
  REQUIRE(reply.ok);
  return json::parse(reply.result_json);
}

}  // namespace

TEST_CASE("each query command returns its backend's JSON", "[operator][server]") {
  Fixture f;
  OperatorClient client(f.path);
  CHECK(result(client.call("status"))["source"] == "status");
  CHECK(result(client.call("stats"))["source"] == "stats");
  CHECK(result(client.call("tubes"))["source"] == "tubes");
  CHECK(result(client.call("log_level", "debug"))["level"] == "debug");
  const Reply bad_level = client.call("log_level", "loud");
  CHECK_FALSE(bad_level.ok);
  CHECK_THAT(bad_level.error, Catch::Contains("unknown level"));
  CHECK(f.backend.levels == std::vector<std::string>{"debug"});
}

TEST_CASE("each cell command reaches the backend; a refusal is an error reply", "[operator][server]") {
  Fixture f;
  f.backend.refused = {"resume"};
  OperatorClient client(f.path);
  const std::vector<std::string> commands{"start", "pause", "stop", "home", "scan", "reset", "shutdown"};
  for (const auto& cmd : commands) CHECK(result(client.call(cmd))["accepted"] == cmd);
  const Reply refused = client.call("resume");
  CHECK_FALSE(refused.ok);
  CHECK_THAT(refused.error, Catch::Contains("resume refused") && Catch::Contains("faulted"));
  auto expected = commands;
  expected.push_back("resume");
  CHECK(f.backend.seen_commands() == expected);
}

TEST_CASE("malformed and unknown requests get error replies and the connection stays", "[operator][server]") {
  Fixture f;
  OperatorClient client(f.path);
  client.send_raw("{\"id\":1,\"cmd\":\n");
  auto reply = parse_reply(*client.read_line(2000));
  CHECK_FALSE(reply.ok);
  CHECK_THAT(reply.error, Catch::Contains("malformed JSON"));
  client.send_raw("\n   \n{\"id\":2,\"cmd\":\"fly\"}\n");  // blank lines are skipped
  reply = parse_reply(*client.read_line(2000));
  CHECK(reply.id_json == "2");
  CHECK_THAT(reply.error, Catch::Contains("unknown command 'fly'") && Catch::Contains("shutdown"));
  client.send_raw(std::string("\xff\xfe{{\n", 5));
  CHECK_FALSE(parse_reply(*client.read_line(2000)).ok);
  CHECK(result(client.call("status"))["state"] == "idle");
  CHECK(f.backend.seen_commands().empty());
  CHECK(f.server.counters().bad_requests == 3);
}

TEST_CASE("an oversized line is refused once, its rest discarded, the connection kept", "[operator][server]") {
  Fixture f;
  OperatorClient client(f.path);
  // A valid command hidden at the end of a 100 KiB line must not run.
  const std::string huge = std::string(100 * 1024, ' ') + "{\"id\":1,\"cmd\":\"start\"}\n";
  client.send_raw(huge);
  const Reply reply = parse_reply(*client.read_line(2000));
  CHECK_FALSE(reply.ok);
  CHECK_THAT(reply.error, Catch::Contains("longer than 65536"));
  CHECK(result(client.call("status"))["state"] == "idle");
  CHECK(f.backend.seen_commands().empty());
  // Exactly 64 KiB is still a line.
  std::string at_limit = "{\"id\":5,\"cmd\":\"status\"}";
  at_limit += std::string(64 * 1024 - at_limit.size(), ' ');
  client.send_raw(at_limit + "\n");
  CHECK(parse_reply(*client.read_line(2000)).ok);
}

TEST_CASE("several clients at once; events go to subscribers only", "[operator][server]") {
  Fixture f;
  OperatorClient watcher(f.path);
  OperatorClient other(f.path);
  OperatorClient late(f.path);
  CHECK(result(watcher.call("events"))["streaming"] == true);
  CHECK(result(other.call("status"))["state"] == "idle");
  f.server.publish_event(R"({"kind":"state","to":"scanning"})");
  f.server.publish_event(R"({"kind":"pick","ok":true})");
  const auto first = watcher.next(2000);
  const auto second = watcher.next(2000);
  REQUIRE(first);
  REQUIRE(second);
  CHECK(first->is_event);
  CHECK(json::parse(first->result_json)["to"] == "scanning");
  CHECK(json::parse(second->result_json)["kind"] == "pick");
  CHECK_FALSE(other.next(200));  // not subscribed: nothing arrives
  // A subscriber can still send requests; the events that come meanwhile are skipped by call().
  f.server.publish_event(R"({"kind":"insert"})");
  CHECK(result(watcher.call("stats"))["source"] == "stats");
  CHECK(result(late.call("tubes"))["source"] == "tubes");
  CHECK(f.server.counters().connections == 3);
}

TEST_CASE("a client that half-closes after its request still gets the reply", "[operator][server]") {
  Fixture f;
  OperatorClient client(f.path);
  client.send_raw("{\"id\":1,\"cmd\":\"status\"}\n");
  // shutdown(SHUT_WR) like `socat` does at the end of its input.
  const int fd = socket(AF_UNIX, SOCK_STREAM, 0);
  sockaddr_un address{};
  address.sun_family = AF_UNIX;
  std::strcpy(address.sun_path, f.path.c_str());
  REQUIRE(connect(fd, reinterpret_cast<sockaddr*>(&address), sizeof address) == 0);
  const std::string request = "{\"id\":2,\"cmd\":\"stats\"}\n";
  REQUIRE(write(fd, request.data(), request.size()) == static_cast<ssize_t>(request.size()));
  shutdown(fd, SHUT_WR);
  std::string got;
  char buffer[512];
  ssize_t n = 0;
  while ((n = read(fd, buffer, sizeof buffer)) > 0) got.append(buffer, static_cast<std::size_t>(n));
  close(fd);
  CHECK(parse_reply(got.substr(0, got.find('\n'))).ok);
  CHECK(parse_reply(*client.read_line(2000)).ok);
}

TEST_CASE("the socket file: mode 0660, removed on stop, stale replaced, live refused", "[operator][server]") {
  TempDir dir;
  FakeBackend backend;
  const std::string path = dir.file("op.sock");
  {
    OperatorServer server(backend, {path, std::nullopt});
    server.start();
    struct stat info {};
    REQUIRE(stat(path.c_str(), &info) == 0);
    CHECK(S_ISSOCK(info.st_mode));
    CHECK((info.st_mode & 0777) == 0660);

    OperatorServer second(backend, {path, std::nullopt});
    CHECK_THROWS_WITH(second.start(), Catch::Contains("another daemon is listening"));
    CHECK(std::filesystem::exists(path));  // the refused one did not remove the live socket
    OperatorClient client(path);
    CHECK(client.call("status").ok);
    server.stop();
    CHECK_FALSE(std::filesystem::exists(path));
  }
  // A socket file nobody listens on, as a SIGKILLed daemon leaves it.
  const int fd = socket(AF_UNIX, SOCK_STREAM, 0);
  sockaddr_un address{};
  address.sun_family = AF_UNIX;
  std::strcpy(address.sun_path, path.c_str());
  REQUIRE(bind(fd, reinterpret_cast<sockaddr*>(&address), sizeof address) == 0);
  close(fd);
  REQUIRE(std::filesystem::exists(path));
  CHECK_THROWS_WITH(OperatorClient(path), Catch::Contains("not running"));
  OperatorServer server(backend, {path, std::nullopt});
  server.start();
  OperatorClient client(path);
  CHECK(client.call("status").ok);

  // A regular file in the way is never deleted.
  const std::string file = dir.file("plain");
  { std::FILE* out = std::fopen(file.c_str(), "w"); std::fclose(out); }
  OperatorServer blocked(backend, {file, std::nullopt});
  CHECK_THROWS_WITH(blocked.start(), Catch::Contains("not a socket"));
  CHECK(std::filesystem::exists(file));
}

TEST_CASE("no daemon: the client names the cause", "[operator][client]") {
  TempDir dir;
  CHECK_THROWS_WITH(OperatorClient(dir.file("none.sock")), Catch::Contains("pelletcelld is not running"));
}

namespace {

// In a forked child (async-signal-safe calls only): become uid/gid, connect, send a status
// request and classify the answer. Exit 10: refused with permission denied, 11: served,
// 12: could not connect, 13: something else.
[[noreturn]] void connect_as(const std::string& path, uid_t uid, gid_t gid) {
  if (setgroups(0, nullptr) != 0 || setgid(gid) != 0 || setuid(uid) != 0) _exit(13);
  const int fd = socket(AF_UNIX, SOCK_STREAM, 0);
  sockaddr_un address{};
  address.sun_family = AF_UNIX;
  std::memcpy(address.sun_path, path.c_str(), path.size() + 1);
  if (connect(fd, reinterpret_cast<sockaddr*>(&address), sizeof address) != 0) _exit(12);
  const char request[] = "{\"id\":1,\"cmd\":\"status\"}\n";
  // A refused peer may find the connection closed already: no SIGPIPE, and read the refusal.
  [[maybe_unused]] const ssize_t sent = send(fd, request, sizeof request - 1, MSG_NOSIGNAL);
  char buffer[1024] = {};
  std::size_t got = 0;
  ssize_t n = 0;
  while (got < sizeof buffer - 1 && (n = read(fd, buffer + got, sizeof buffer - 1 - got)) > 0) {
    got += static_cast<std::size_t>(n);
    if (std::memchr(buffer, '\n', got)) break;
  }
  if (std::strstr(buffer, "permission denied")) _exit(10);
  if (std::strstr(buffer, "\"ok\":true")) _exit(11);
  _exit(13);
}

int child_result(const std::string& path, uid_t uid, gid_t gid) {
  const pid_t pid = fork();
  if (pid == 0) connect_as(path, uid, gid);
  int status = 0;
  waitpid(pid, &status, 0);
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

}  // namespace

TEST_CASE("a peer outside the group is refused by SO_PEERCRED, a member is served", "[operator][peer]") {
  if (geteuid() != 0) {
    WARN("SKIPPED: the peer test needs root (it setuid's a child to nobody)");
    return;
  }
  TempDir dir;
  chmod(dir.path.c_str(), 0755);
  FakeBackend backend;
  const std::string path = dir.file("op.sock");
  const gid_t socket_group = 4242;
  OperatorServer server(backend, {path, socket_group});
  server.start();
  struct stat info {};
  REQUIRE(stat(path.c_str(), &info) == 0);
  CHECK(info.st_gid == socket_group);
  // The file mode alone keeps nobody out; open it up so the kernel's peer check is what is tested.
  REQUIRE(chmod(path.c_str(), 0666) == 0);
  CHECK(child_result(path, 65534, 65534) == 10);
  CHECK(server.counters().refused_peers == 1);
  CHECK(child_result(path, 65534, socket_group) == 11);
  // With the default mode 0660 a stranger cannot even connect.
  REQUIRE(chmod(path.c_str(), 0660) == 0);
  CHECK(child_result(path, 65534, 65534) == 12);
  CHECK(backend.seen_commands().empty());
}
