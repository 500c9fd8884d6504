// pelletctl's human output of the operator results.
#include <catch2/catch.hpp>

#include "tools/pelletctl/operator_format.h"

using pelletcell::cli::format_event;
using pelletcell::cli::format_result;

TEST_CASE("status reads as state, cause, counts and tubes", "[pelletctl][operator]") {
  const std::string text = format_result("status", R"({"state":"picking","cause":"pellet 2 of scan 0",
    "since_s":1.5,"fault":"","batch_left":3,"held_detection":2,
    "counters":{"scans":1,"picks_attempted":4,"picks_ok":3,"failed_picks":1,"inserted":2,"dropped":0},
    "tube_fill":[2,0]})");
  CHECK_THAT(text, Catch::Contains("picking (pellet 2 of scan 0), for 1.50 s"));
  CHECK_THAT(text, Catch::Contains("holding    detection 2"));
  CHECK_THAT(text, Catch::Contains("picks 4 (3 ok, 1 failed), inserted 2"));
  CHECK_THAT(text, Catch::Contains("[2,0]"));
  CHECK_THAT(format_result("status", R"({"state":"faulted","fault":"RSI link lost"})"),
             Catch::Contains("fault      RSI link lost"));
}

TEST_CASE("tubes are a table; accepted commands one line; others key per line", "[pelletctl][operator]") {
  const std::string tubes = format_result("tubes", R"({"tubes":[{"fill":3,"capacity":20,"mark":"ok"},
    {"fill":20,"capacity":20,"mark":"full"}]})");
  CHECK_THAT(tubes, Catch::Contains("   1    20        20  full"));
  CHECK(format_result("start", R"({"accepted":"start"})") == "start: accepted\n");
  const std::string stats = format_result("stats", R"({"inserted":5,"pick_success_rate":0.5})");
  CHECK_THAT(stats, Catch::Contains("inserted           5\n"));
  CHECK_THAT(stats, Catch::Contains("pick_success_rate  0.50\n"));
  CHECK(format_result("stats", "not json") == "not json\n");
}

TEST_CASE("an event is one line: kind, transition, the other fields", "[pelletctl][operator]") {
  CHECK(format_event(R"({"kind":"state","from":"idle","to":"scanning","cause":"scan 0","seq":1,"t_ns":5})") ==
        "state idle -> scanning cause=scan 0\n");
  CHECK(format_event(R"({"kind":"insert","tube":1,"fill":4})") == "insert fill=4 tube=1\n");
}
