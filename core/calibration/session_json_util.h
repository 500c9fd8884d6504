#pragma once
// Internal to core_calibration (the *_session_json.cpp files only; nlohmann stays out of the
// public headers): the checks the three calibration session files share, so that a bad file gets
// the same error shape from each: "<source>: <JSON path>: <what is wrong>".
#include <nlohmann/json.hpp>

#include <set>
#include <string>
#include <string_view>

#include "core/geometry/kuka.h"

namespace pelletcell::session_json {

using json = nlohmann::json;

struct Ctx {
  const std::string& source;
  [[noreturn]] void fail(const std::string& where, const std::string& what) const;
};

// The parsed root object after checking that it is an object with "format" == format and
// "version" == version; the caller checks its other keys.
json parse_root(std::string_view text, const Ctx& ctx, const char* format, int version);

// note, if given, follows the message (e.g. a reminder of what the object holds).
void only_keys(const Ctx& ctx, const json& obj, const std::set<std::string>& allowed,
               const std::string& where, const std::string& note = "");
double number(const Ctx& ctx, const json& j, const std::string& where);
int integer(const Ctx& ctx, const json& j, const std::string& where, int lo, int hi);
const json& member(const Ctx& ctx, const json& obj, const char* key, const std::string& where);
// A KUKA frame {x, y, z (mm), a, b, c (deg)}; unknown_key_note as for only_keys.
KukaFrame frame(const Ctx& ctx, const json& j, const std::string& where,
                const std::string& unknown_key_note = "");
json frame_json(const KukaFrame& f);

}  // namespace pelletcell::session_json
