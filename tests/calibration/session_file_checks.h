#pragma once
// What the session-file suites share: one spot of a valid file edited, and the parser's error
// expected to name it (a FileFormatError, never a crash).
#include <catch2/catch.hpp>

#include <string>

#include "core/common/error.h"

namespace pelletcell::test {

// text with the first `from` replaced by `to`; `from` must be there (a typo in a test fails it).
inline std::string replace(std::string text, const std::string& from, const std::string& to) {
  const auto at = text.find(from);
  REQUIRE(at != std::string::npos);
  return text.replace(at, from.size(), to);
}

// parse(text, "s.json") throws a FileFormatError whose message contains fragment.
template <class Parse>
void require_file_error(Parse parse, const std::string& text, const std::string& fragment) {
  INFO(text);
  CHECK_THROWS_WITH(parse(text, "s.json"), Catch::Contains(fragment));
  CHECK_THROWS_AS(parse(text, "s.json"), FileFormatError);
}

}  // namespace pelletcell::test
