#pragma once
/// \file
/// HAMON_ASSERT(cond, msg): checks a precondition of a hamon function. A
/// broken one is a bug in the caller. By default it prints and aborts; define
/// HAMON_ASSERT_THROWS to make it throw hamon::AssertionError (hamon's tests do),
/// or define HAMON_ASSERT yourself before including hamon.
#include <cstdio>
#include <cstdlib>
#include <sstream>
#include <string>

#include "hamon/core/error.hpp"

namespace hamon::detail {

[[noreturn]] inline void assertion_failed(const char* expr, const std::string& msg, const char* file,
                                          int line) {
  std::ostringstream os;
  os << file << ':' << line << ": precondition failed: " << expr;
  if (!msg.empty()) os << " (" << msg << ')';
#if defined(HAMON_ASSERT_THROWS)
  throw AssertionError(os.str());
#else
  std::fputs(os.str().c_str(), stderr);
  std::fputc('\n', stderr);
  std::abort();
#endif
}

}  // namespace hamon::detail

#ifndef HAMON_ASSERT
#define HAMON_ASSERT(cond, msg)                                                          \
  do {                                                                                   \
    if (!(cond)) {                                                                       \
      std::ostringstream hamon_assert_os_;                                               \
      hamon_assert_os_ << msg;                                                           \
      ::hamon::detail::assertion_failed(#cond, hamon_assert_os_.str(), __FILE__, __LINE__); \
    }                                                                                    \
  } while (false)
#endif
