// SPDX-License-Identifier: AGPL-3.0-or-later
// JSON as text that never throws: a string that is not UTF-8 (a glTF node name, a path, a
// message quoting either) has its invalid bytes replaced by U+FFFD instead of aborting the
// writer (nlohmann's type_error 316).
#pragma once

#include <nlohmann/json.hpp>

#include <string>

namespace probebake {

template <typename Json>
std::string jsonText(const Json& j, int indent = -1) {
  return j.dump(indent, ' ', false, nlohmann::detail::error_handler_t::replace);
}

}  // namespace probebake
