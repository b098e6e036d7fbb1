#pragma once
/// @file
/// The three tiers of failure (docs/method.md, "Outcomes"):
///  - bad input throws `InputError` (or `Error`) naming the file, line and column and the fix;
///  - numerical outcomes (no convergence, undetermined geometry) are data in `solve::Summary`;
///  - broken internal contracts hit `LEVERARM_ASSERT`, which throws `InternalError`.
/// The library never prints and never catches everything.

#include <stdexcept>
#include <string>

namespace leverarm {

/// Base of every exception the library throws on purpose.
class Error : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Where something was written in an input file. `line` and `column` are 1-based; 0 = unknown.
struct SourceLocation {
  std::string file;
  int line = 0;
  int column = 0;
  /// "file:line:column", leaving out what is unknown.
  [[nodiscard]] std::string str() const;
};

/// Bad input: a file that cannot be read, a value of the wrong kind or range, an unknown name.
/// `what()` is "file:line:column: message"; `message` alone is kept for tests.
class InputError : public Error {
 public:
  InputError(SourceLocation where, std::string const& message);
  [[nodiscard]] SourceLocation const& where() const { return where_; }
  [[nodiscard]] std::string const& message() const { return message_; }

 private:
  SourceLocation where_;
  std::string message_;
};

/// A broken internal contract (a bug in leverarm, not in the input).
class InternalError : public Error {
 public:
  using Error::Error;
};

[[noreturn]] void assertion_failed(char const* condition, char const* file, int line, std::string const& why);

}  // namespace leverarm

/// Checks an internal contract; on failure throws InternalError naming the condition.
#define LEVERARM_ASSERT(condition, why)                                                    \
  do {                                                                                     \
    if (!(condition)) ::leverarm::assertion_failed(#condition, __FILE__, __LINE__, (why)); \
  } while (false)
