// A duration as progress lines show it: "1h02m" from an hour on, else "3m05s".
//
//   std::fprintf(stderr, "eta %s\n", agent::duration_text(seconds).c_str());
//
// Used by `loadkit train`'s progress and `loadkit sweep run`'s status line, so both read alike.
#pragma once

#include <cstdio>
#include <string>

namespace agent {

inline std::string duration_text(double seconds) {
  char b[32];
  const long t = seconds > 0 ? static_cast<long>(seconds) : 0;
  if (t >= 3600)
    std::snprintf(b, sizeof b, "%ldh%02ldm", t / 3600, (t / 60) % 60);
  else
    std::snprintf(b, sizeof b, "%ldm%02lds", t / 60, t % 60);
  return b;
}

}  // namespace agent
