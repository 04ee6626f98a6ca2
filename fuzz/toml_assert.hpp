// fuzz/toml_assert.hpp — toml++ assertion hook for the fuzz build (force-included into
// arenite_io_fuzz, where toml++ is compiled header-only with assertions on).
//
// Every toml++ internal assertion still aborts (a finding), except known-benign
// preconditions of toml++ 3.3 that malformed input can violate and whose very next branch
// reports the proper parse_error (checked against Debian's libtomlplusplus.so, which
// release builds use and where these assertions compile to nothing):
//   parse_key():   "[=]", "[[[1]]]" (marzer/tomlplusplus issue #294, fixed by PR #301)
//                  -> "expected bare key starting character or string delimiter"
//   parse_value(): "a = [1, }" -> "could not determine value type"
//   parse_value()'s scan lambda (operator()): "a = 2000-01-01 0 =" (a date, a space and a
//                  one-digit time) -> "could not determine value type"
#pragma once

#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <initializer_list>

namespace arenite::fuzz {
constexpr void toml_assert(bool ok, const char* expr, const char* function, const char* file,
                           int line) {
  if (ok) return;
  struct Benign {
    const char* function;
    const char* expr;
  };
  for (const Benign& b :
       {Benign{"parse_key", "is_bare_key_character(*cp) || is_string_delimiter(*cp)"},
        Benign{"parse_value", "!is_value_terminator(*cp)"},
        Benign{"operator()", "!is_value_terminator(*cp)"}})
    if (std::strcmp(function, b.function) == 0 && std::strcmp(expr, b.expr) == 0) return;
  std::fprintf(stderr, "%s:%d: toml++ assertion failed in %s: %s\n", file, line, function, expr);
  std::abort();
}
}  // namespace arenite::fuzz

#define TOML_ASSERT(expr) \
  ::arenite::fuzz::toml_assert(static_cast<bool>(expr), #expr, __func__, __FILE__, __LINE__)
