#pragma once
// A read-only YAML tree built from libyaml's event parser, for the project-file reader: only what
// the reader needs (scalars, sequences, mappings, aliases resolved, 1-based line and column of
// every node). libyaml's event parser is the faster of the two YAML libraries Debian ships, and
// this tree costs one pass over its events (docs/performance.md, "Reading the project file"). A mapping keeps
// its keys in file order; a key given twice is kept twice, so that the reader can name both.
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "leverarm/core/error.hpp"

namespace leverarm::io::yaml {

class Node {
 public:
  enum class Kind { absent, null, scalar, sequence, map };

  [[nodiscard]] bool IsMap() const { return kind_ == Kind::map; }
  [[nodiscard]] bool IsSequence() const { return kind_ == Kind::sequence; }
  [[nodiscard]] bool IsScalar() const { return kind_ == Kind::scalar; }
  [[nodiscard]] bool IsNull() const { return kind_ == Kind::null; }
  /// False for the absent node that a lookup of a missing key or index returns.
  explicit operator bool() const { return kind_ != Kind::absent; }
  /// The text of a scalar (empty for other kinds).
  [[nodiscard]] std::string const& Scalar() const { return text_; }
  /// Entries of a sequence or mapping.
  [[nodiscard]] std::size_t size() const { return IsMap() ? entries_.size() : items_.size(); }
  [[nodiscard]] Node const& operator[](std::size_t index) const;
  /// The value of the first entry with this key (scalar keys), or the absent node.
  [[nodiscard]] Node const& operator[](std::string_view key) const;
  [[nodiscard]] std::vector<Node> const& items() const { return items_; }
  [[nodiscard]] std::vector<std::pair<Node, Node>> const& entries() const { return entries_; }
  [[nodiscard]] int line() const { return line_; }      ///< 1-based; 0 for the absent node
  [[nodiscard]] int column() const { return column_; }  ///< 1-based; 0 for the absent node

 private:
  friend class Builder;
  Kind kind_ = Kind::absent;
  std::string text_;
  std::vector<Node> items_;
  std::vector<std::pair<Node, Node>> entries_;
  int line_ = 0, column_ = 0;
};

/// Parses the one document of `text`. Throws InputError at the line and column of a syntax error,
/// or of a second document.
[[nodiscard]] Node parse(std::string const& text, std::string const& source_name);

}  // namespace leverarm::io::yaml
