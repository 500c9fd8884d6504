// The operator protocol's pure parts: request parsing, replies, line framing, the peer rule.
#include <catch2/catch.hpp>

#include <nlohmann/json.hpp>

#include "core/common/error.h"
#include "daemon/operator/line_framer.h"
#include "daemon/operator/peer_policy.h"
#include "daemon/operator/request.h"

using namespace pelletcell::daemon;

TEST_CASE("a well-formed request is parsed with its id and command", "[operator][protocol]") {
  const auto parsed = parse_request(R"({"id":7,"cmd":"status"})");
  REQUIRE(parsed.request);
  CHECK(parsed.request->id_json == "7");
  CHECK(parsed.request->cmd == "status");
  const auto named = parse_request(R"({"id":"abc","cmd":"log_level","level":"debug"})");
  REQUIRE(named.request);
  CHECK(named.request->id_json == "\"abc\"");
  CHECK(named.request->level == "debug");
}

TEST_CASE("bad requests are explained, never accepted", "[operator][protocol]") {
  CHECK_THAT(parse_request("{\"id\":1,\"cmd\":").error, Catch::Contains("malformed JSON"));
  CHECK_THAT(parse_request("[1,2]").error, Catch::Contains("JSON object"));
  CHECK_THAT(parse_request(R"({"cmd":"status"})").error, Catch::Contains("\"id\""));
  CHECK_THAT(parse_request(R"({"id":1.5,"cmd":"status"})").error, Catch::Contains("\"id\""));
  const auto no_cmd = parse_request(R"({"id":4})");
  CHECK_FALSE(no_cmd.request);
  CHECK(no_cmd.id_json == "4");
  const auto unknown = parse_request(R"({"id":5,"cmd":"launch"})");
  CHECK_FALSE(unknown.request);
  CHECK(unknown.id_json == "5");
  CHECK_THAT(unknown.error, Catch::Contains("'launch'"));
  for (const auto known : known_commands()) CHECK_THAT(unknown.error, Catch::Contains(std::string(known)));
  CHECK_THAT(parse_request(R"({"id":6,"cmd":"log_level"})").error, Catch::Contains("level"));
}

TEST_CASE("replies and events are single JSON lines the client parses back", "[operator][protocol]") {
  const std::string ok = reply_ok("3", R"({"a":1})");
  CHECK(ok.back() == '\n');
  CHECK(ok.find('\n') == ok.size() - 1);
  const Reply r = parse_reply(ok.substr(0, ok.size() - 1));
  CHECK(r.ok);
  CHECK(r.id_json == "3");
  CHECK(nlohmann::json::parse(r.result_json) == nlohmann::json{{"a", 1}});

  const std::string error = reply_error("\"x\"", "bad \"quote\"\nand newline");
  CHECK(error.find('\n') == error.size() - 1);
  const Reply e = parse_reply(error);
  CHECK_FALSE(e.ok);
  CHECK(e.id_json == "\"x\"");
  CHECK(e.error == "bad \"quote\"\nand newline");

  const Reply ev = parse_reply(event_line(R"({"kind":"state","to":"idle"})"));
  CHECK(ev.is_event);
  CHECK(nlohmann::json::parse(ev.result_json)["to"] == "idle");

  CHECK_THROWS_AS(parse_reply("not json"), pelletcell::ProtocolError);
  CHECK_THROWS_AS(parse_reply(R"({"id":1})"), pelletcell::ProtocolError);
  const auto line = nlohmann::json::parse(request_line(9, "log_level", "info"));
  CHECK(line == nlohmann::json{{"id", 9}, {"cmd", "log_level"}, {"level", "info"}});
}

TEST_CASE("the framer splits lines and drops the rest of an oversized one", "[operator][framing]") {
  LineFramer framer(8);
  std::vector<FramedLine> out;
  framer.feed("ab\ncd", out);
  REQUIRE(out.size() == 1);
  CHECK(out[0].text == "ab");
  framer.feed("ef\r\n12345678\n", out);
  REQUIRE(out.size() == 3);
  CHECK(out[1].text == "cdef");
  CHECK(out[2].text == "12345678");  // exactly the limit is fine

  out.clear();
  framer.feed("123456789", out);  // one byte over, no newline yet
  REQUIRE(out.size() == 1);
  CHECK(out[0].oversized);
  framer.feed("still the same line", out);
  framer.feed(" end\nok\n", out);
  REQUIRE(out.size() == 2);
  CHECK(out[1].text == "ok");
  CHECK(framer.buffered() == 0);

  out.clear();
  framer.feed("12345\n6789", out);  // oversized across two feeds
  framer.feed("abcde\nz\n", out);  // 9 bytes in all
  REQUIRE(out.size() == 3);
  CHECK(out[0].text == "12345");
  CHECK(out[1].oversized);
  CHECK(out[2].text == "z");
}

TEST_CASE("peer rule: root, our uid, the group as primary or supplementary", "[operator][peer]") {
  const uid_t daemon_uid = 990;
  const gid_t group = 991;
  const std::vector<gid_t> none;
  const std::vector<gid_t> member{100, group};
  CHECK(peer_allowed({1, 0, 0}, daemon_uid, group, none));
  CHECK(peer_allowed({1, daemon_uid, 5}, daemon_uid, group, none));
  CHECK(peer_allowed({1, 1000, group}, daemon_uid, group, none));
  CHECK(peer_allowed({1, 1000, 100}, daemon_uid, group, member));
  CHECK_FALSE(peer_allowed({1, 1000, 100}, daemon_uid, group, std::vector<gid_t>{100, 27}));
  CHECK_FALSE(peer_allowed({1, 1000, group}, daemon_uid, std::nullopt, member));
}

TEST_CASE("the group database answers for root", "[operator][peer]") {
  const auto groups = groups_of_user(0, 0);
  REQUIRE_FALSE(groups.empty());
  CHECK(std::find(groups.begin(), groups.end(), 0u) != groups.end());
  CHECK(group_id("root") == std::optional<gid_t>(0));
  CHECK_FALSE(group_id("no-such-group-pelletcell-test"));
}

TEST_CASE("random bytes never crash the request parser or the framer", "[operator][fuzz]") {
  std::uint32_t state = 12345;
  const auto next = [&state] {
    state = state * 1664525u + 1013904223u;
    return state >> 24;
  };
  const std::string alphabet = "{}[]\":,0123456789abcdefidcmstatu \n\\\x01\xff";
  LineFramer framer(64);
  std::vector<FramedLine> lines;
  for (int round = 0; round < 2000; ++round) {
    std::string bytes;
    const auto length = next() % 80;
    for (std::uint32_t i = 0; i < length; ++i) bytes += alphabet[next() % alphabet.size()];
    lines.clear();
    framer.feed(bytes, lines);
    for (const auto& line : lines) {
      CHECK(line.text.size() <= 64);
      const ParsedRequest parsed = parse_request(line.text);
      CHECK(parsed.request.has_value() == parsed.error.empty());
      CHECK_NOTHROW(nlohmann::json::parse(reply_error(parsed.id_json, parsed.error)));
    }
  }
}
