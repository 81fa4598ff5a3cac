// qdgrasp/common/error.hpp: the project's exception types and the QDGRASP_THROW_UNLESS macro.
//
// Three kinds of failure (docs/style.md, point 6): bad user input throws one of these types with
// the offending value in the message; broken internal invariants are debug asserts; expected
// physics outcomes are data. Every module may include this header (it depends on nothing).
#pragma once

#include <sstream>
#include <stdexcept>
#include <string>

namespace qdgrasp {

/// Base of every exception qdgrasp throws on purpose.
class Error : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// A caller passed a value that violates a documented precondition (wrong size, NaN, inverted
/// bounds, incompatible knobs...). The message names the parameter and the value.
class InvalidArgument : public Error {
 public:
  using Error::Error;
};

namespace detail {
template <typename... Parts>
[[nodiscard]] std::string concat(const Parts&... parts) {
  std::ostringstream out;
  out.precision(17);
  (out << ... << parts);
  return out.str();
}
}  // namespace detail

}  // namespace qdgrasp

/// Throws qdgrasp::InvalidArgument with a message built from the remaining arguments when
/// `condition` is false, e.g.
///   QDGRASP_THROW_UNLESS(sigma > 0, "GaussianMutation: sigma must be > 0, got ", sigma);
#define QDGRASP_THROW_UNLESS(condition, ...)                                   \
  do {                                                                         \
    if (!(condition)) {                                                        \
      throw ::qdgrasp::InvalidArgument(::qdgrasp::detail::concat(__VA_ARGS__)); \
    }                                                                          \
  } while (false)
