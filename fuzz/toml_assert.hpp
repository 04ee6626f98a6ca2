// fuzz/toml_assert.hpp — toml++ assertion hook for the fuzz build (force-included into
// arenite_io_fuzz, where toml++ is compiled header-only with assertions on).
//
// Every toml++ internal assertion still aborts (a finding), except one known-benign
// precondition in toml++ 3.3's parse_key(): a table header such as "[=]" or "[[[1]]]"
// reaches it with a character that is not a key start, and the very next branch reports
// the proper parse_error ("expected bare key starting character or string delimiter").
// Upstream: marzer/tomlplusplus issue #294, fixed by pull request #301. Release builds use
// Debian's GCC-compiled libtomlplusplus.so, where the assertion compiles to nothing.
#pragma once

#include <cstdio>
#include <cstdlib>
#include <cstring>

namespace arenite::fuzz {
constexpr void toml_assert(bool ok, const char* expr, const char* file, int line) {
  if (ok) return;
  if (std::strcmp(expr, "is_bare_key_character(*cp) || is_string_delimiter(*cp)") == 0) return;
  std::fprintf(stderr, "%s:%d: toml++ assertion failed: %s\n", file, line, expr);
  std::abort();
}
}  // namespace arenite::fuzz

#define TOML_ASSERT(expr) ::arenite::fuzz::toml_assert(static_cast<bool>(expr), #expr, __FILE__, __LINE__)
