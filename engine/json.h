// JSON output of the product: every `--json` line and every JSON file is built as an
// engine::Json (nlohmann-json's ordered_json, so keys keep the order they are set in) and
// turned into text by json_text(), never by printf:
//
//   engine::Json j;
//   j["bench"] = "env";
//   j["steps_per_sec"] = engine::decimals(sps, 0);  // the figure's meaningful digits
//   std::printf("%s\n", engine::json_text(j).c_str());  // {"bench":"env","steps_per_sec":...}
//
// Strings are escaped by the library; bytes that are not UTF-8 (a path, say) become U+FFFD
// instead of failing the output. A NaN or infinite number is written as null (nlohmann's
// rule), so every output parses as JSON; readers treat null as "not measured / undefined".
#pragma once

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <nlohmann/json.hpp>
#include <string>

namespace engine {

using Json = nlohmann::ordered_json;

// x rounded to `places` decimals, or to `digits` significant digits, exactly as printf's
// "%.Nf" / "%.Ng" rounded it when the outputs were printf-formatted (the text is read back,
// so the JSON shows the same digits); non-finite values pass through (and print as null).
inline double decimals(double x, int places) {
  if (!std::isfinite(x)) return x;
  char b[400];  // %.Nf of the largest double has 309 integer digits
  std::snprintf(b, sizeof b, "%.*f", places, x);
  return std::strtod(b, nullptr);
}
inline double significant(double x, int digits) {
  if (!std::isfinite(x)) return x;
  char b[64];
  std::snprintf(b, sizeof b, "%.*g", digits, x);
  return std::strtod(b, nullptr);
}

// Compact one-line text (indent < 0) or indented text (indent >= 0) of `j`.
inline std::string json_text(const Json& j, int indent = -1) {
  return j.dump(indent, ' ', /*ensure_ascii=*/false, nlohmann::json::error_handler_t::replace);
}

}  // namespace engine
