// The error types of the three tiers (error.hpp): what an InputError prints, with file, line and column.
#include "leverarm/core/error.hpp"

#include <fmt/format.h>

#include "leverarm/core/text.hpp"

namespace leverarm {

std::string const& FileName::str() const {
  static std::string const kNone;
  return name_ ? *name_ : kNone;
}

std::string SourceLocation::str() const {
  std::string name = printable(file.str(), 0);  // a path with control characters or invalid bytes
  if (line <= 0) return name;
  if (column <= 0) return fmt::format("{}:{}", name, line);
  return fmt::format("{}:{}:{}", name, line, column);
}

namespace {
std::string located(SourceLocation const& where, std::string const& message) {
  std::string const place = where.str();
  return place.empty() ? message : place + ": " + message;
}
}  // namespace

InputError::InputError(SourceLocation where, std::string const& message)
    : Error(located(where, message)), where_(std::move(where)), message_(message) {}

void assertion_failed(char const* condition, char const* file, int line, std::string const& why) {
  throw InternalError(fmt::format("internal error: {} ({}:{}): {}", condition, file, line, why));
}

}  // namespace leverarm
