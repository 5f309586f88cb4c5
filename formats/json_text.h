#pragma once
// JSON as text, the one way the project writes it: a string that is not UTF-8 (a file name in
// Latin-1, an argument of the command line) gets its bad bytes replaced by U+FFFD, where a plain
// dump() would throw and fail the job at its very end, after all its work.
#include <string>

#include <nlohmann/json.hpp>

namespace unscatter {

/// `value` as JSON text, on one line (indent < 0) or indented; never throws on bad UTF-8.
template <class Json>
std::string json_text(const Json& value, int indent = -1) {
  return value.dump(indent, ' ', false, nlohmann::json::error_handler_t::replace);
}

}  // namespace unscatter
