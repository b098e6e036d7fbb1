#pragma once
/// @file
/// The three tiers of failure (FORMAT.md's exit codes, core/exit_code.hpp):
///  - bad input throws `InputError` (or `Error`) naming the file, line and column and the fix;
///  - numerical outcomes (no convergence, undetermined geometry) are data in `solve::Summary`;
///  - broken internal contracts hit `LEVERARM_ASSERT`, which throws `InternalError`.
/// The library never prints and never catches everything.

#include <memory>
#include <stdexcept>
#include <string>

namespace leverarm {

/// Base of every exception the library throws on purpose.
class Error : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// A file's name, shared by every location in the file: each observation, point and finding
/// keeps one, and a copy of a location copies a pointer, not the name (a heap block per copy,
/// before). Readers make one per file and hand out copies.
class FileName {
 public:
  FileName() = default;
  // Implicit both ways: a name is a FileName wherever a location is built or printed.
  // NOLINTNEXTLINE(google-explicit-constructor,hicpp-explicit-conversions)
  FileName(std::string name) : name_(std::make_shared<std::string const>(std::move(name))) {}
  // NOLINTNEXTLINE(google-explicit-constructor,hicpp-explicit-conversions)
  FileName(char const* name) : FileName(std::string(name)) {}
  // NOLINTNEXTLINE(google-explicit-constructor,hicpp-explicit-conversions)
  operator std::string const&() const { return str(); }
  [[nodiscard]] std::string const& str() const;
  friend bool operator==(FileName const& a, FileName const& b) { return a.str() == b.str(); }

 private:
  std::shared_ptr<std::string const> name_;
};

/// Where something was written in an input file. `line` and `column` are 1-based; 0 = unknown.
struct SourceLocation {
  FileName file;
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
