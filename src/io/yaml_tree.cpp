// The YAML tree built from libyaml's events: the parser loop, the limits on depth, nodes and
// scalar bytes, aliases expanded, and the line and column of every node.
#include "yaml_tree.hpp"

#include <fmt/format.h>
#include <yaml.h>

#include <map>
#include <memory>

namespace leverarm::io::yaml {

namespace {
Node const kAbsent{};
// A project needs fewer than 10 levels; the tree is built by recursion, one frame a level, so
// the depth is limited before 20 000 nested `[` could overflow the stack.
constexpr int kMaxDepth = 100;
// What the tree may hold, aliases expanded into copies: a 500-station network of 90 000
// observations is 0.15 M nodes and 2.5 MB of scalars. Nested aliases can multiply a 473-byte file
// into a billion nodes; at about 200 bytes a node (more under the sanitizers) 1 M nodes is the
// most a tree may take.
constexpr std::size_t kMaxNodes = std::size_t{1} << 20;
constexpr std::size_t kMaxScalarBytes = std::size_t{16} << 20;
}  // namespace

Node const& Node::operator[](std::size_t index) const {
  return IsSequence() && index < items_.size() ? items_[index] : kAbsent;
}

Node const& Node::operator[](std::string_view key) const {
  if (!IsMap()) return kAbsent;
  for (auto const& [k, v] : entries_) {
    if (k.IsScalar() && k.text_ == key) return v;
  }
  return kAbsent;
}

class Builder {
 public:
  Builder(std::string const& text, std::string source) : text_(text), source_(std::move(source)) {
    yaml_parser_initialize(&parser_);
    yaml_parser_set_input_string(&parser_, reinterpret_cast<unsigned char const*>(text.data()), text.size());
  }
  ~Builder() { yaml_parser_delete(&parser_); }
  Builder(Builder const&) = delete;
  Builder& operator=(Builder const&) = delete;

  Node document() {
    Event e = next();  // stream start
    e = next();
    if (e.get().type == YAML_STREAM_END_EVENT) {
      Node empty;
      empty.kind_ = Node::Kind::null;
      empty.line_ = empty.column_ = 1;
      return empty;
    }
    // e is the document start.
    Node root = node(next());
    next();  // document end
    Event after = next();
    if (after.get().type == YAML_DOCUMENT_START_EVENT) {
      throw InputError({source_, static_cast<int>(after.get().start_mark.line) + 1,
                        static_cast<int>(after.get().start_mark.column) + 1},
                       "a second YAML document starts here: a project file holds one (remove the `---` and "
                       "what follows, or split the file)");
    }
    return root;
  }

 private:
  // One parsed event, freed when it goes out of scope.
  class Event {
   public:
    Event() = default;
    explicit Event(yaml_event_t e) : e_(e), owned_(true) {}
    Event(Event&& o) noexcept : e_(o.e_), owned_(o.owned_) { o.owned_ = false; }
    Event& operator=(Event&& o) noexcept {
      if (this != &o) {
        if (owned_) yaml_event_delete(&e_);
        e_ = o.e_;
        owned_ = o.owned_;
        o.owned_ = false;
      }
      return *this;
    }
    Event(Event const&) = delete;
    Event& operator=(Event const&) = delete;
    ~Event() {
      if (owned_) yaml_event_delete(&e_);
    }
    [[nodiscard]] yaml_event_t const& get() const { return e_; }

   private:
    yaml_event_t e_{};
    bool owned_ = false;
  };

  Event next() {
    yaml_event_t e;
    if (!yaml_parser_parse(&parser_, &e)) {
      std::string message = "YAML syntax error: ";
      message += parser_.problem ? parser_.problem : "malformed YAML";
      if (parser_.context) message += std::string(" (") + parser_.context + ")";
      // libyaml's words for a tab in the indentation do not say so.
      if (tab_indented(parser_.problem_mark.line))
        message = "a tab indents this line: YAML indents with spaces only (replace the tab by spaces)";
      throw InputError({source_, static_cast<int>(parser_.problem_mark.line) + 1,
                        static_cast<int>(parser_.problem_mark.column) + 1},
                       message);
    }
    return Event(e);
  }

  // What a subtree adds to the tree: its nodes and scalar bytes, aliases expanded.
  struct Weight {
    std::size_t nodes = 0, bytes = 0;
  };

  void count(Weight w, int line, int column) {
    total_.nodes += w.nodes;
    total_.bytes += w.bytes;
    if (total_.nodes > kMaxNodes || total_.bytes > kMaxScalarBytes)
      throw InputError(
          {source_, line, column},
          fmt::format("the YAML holds more than {} M nodes or {} MB of text by here (aliases counted as "
                      "copies): a project file needs far less (a 500-station survey has 0.15 M); write "
                      "fewer values, or fewer nested aliases",
                      kMaxNodes >> 20, kMaxScalarBytes >> 20));
  }

  Node node(Event e) {
    yaml_event_t const& ev = e.get();
    Node n;
    n.line_ = static_cast<int>(ev.start_mark.line) + 1;
    n.column_ = static_cast<int>(ev.start_mark.column) + 1;
    Weight const before = total_;
    char const* anchor = nullptr;
    switch (ev.type) {
      case YAML_ALIAS_EVENT: {
        auto const it = anchors_.find(reinterpret_cast<char const*>(ev.data.alias.anchor));
        if (it == anchors_.end())
          throw InputError({source_, n.line_, n.column_},
                           "YAML alias to an anchor that is not defined before it");
        count(weights_[it->first], n.line_, n.column_);
        Node copy = it->second;
        copy.line_ = n.line_;  // an error inside is reported where the alias is used
        copy.column_ = n.column_;
        return copy;
      }
      case YAML_SCALAR_EVENT: {
        count({1, ev.data.scalar.length}, n.line_, n.column_);
        n.text_.assign(reinterpret_cast<char const*>(ev.data.scalar.value), ev.data.scalar.length);
        bool const plain = ev.data.scalar.style == YAML_PLAIN_SCALAR_STYLE;
        bool const null_text =
            n.text_.empty() || n.text_ == "~" || n.text_ == "null" || n.text_ == "Null" || n.text_ == "NULL";
        n.kind_ = plain && null_text ? Node::Kind::null : Node::Kind::scalar;
        anchor = reinterpret_cast<char const*>(ev.data.scalar.anchor);
        break;
      }
      case YAML_SEQUENCE_START_EVENT: {
        n.kind_ = Node::Kind::sequence;
        anchor = reinterpret_cast<char const*>(ev.data.sequence_start.anchor);
        std::string const name = anchor ? anchor : "";
        Deeper const deeper(*this, n);
        count({1, 0}, n.line_, n.column_);
        for (Event child = next(); child.get().type != YAML_SEQUENCE_END_EVENT; child = next())
          n.items_.push_back(node(std::move(child)));
        if (!name.empty()) remember(name, n, before);
        return n;
      }
      case YAML_MAPPING_START_EVENT: {
        n.kind_ = Node::Kind::map;
        anchor = reinterpret_cast<char const*>(ev.data.mapping_start.anchor);
        std::string const name = anchor ? anchor : "";
        Deeper const deeper(*this, n);
        count({1, 0}, n.line_, n.column_);
        for (Event key = next(); key.get().type != YAML_MAPPING_END_EVENT; key = next()) {
          yaml_mark_t const key_end = key.get().end_mark;
          Node k = node(std::move(key));
          Node v = node(next());
          // An empty value (`frame:`) is where its key ends, not at the next line's token.
          if (v.IsNull() && v.text_.empty() && v.line_ > static_cast<int>(key_end.line) + 1) {
            v.line_ = static_cast<int>(key_end.line) + 1;
            v.column_ = static_cast<int>(key_end.column) + 2;
          }
          n.entries_.emplace_back(std::move(k), std::move(v));
        }
        if (!name.empty()) remember(name, n, before);
        return n;
      }
      default:
        throw InputError({source_, n.line_, n.column_}, "YAML: unexpected structure here");
    }
    if (anchor) remember(anchor, n, before);
    return n;
  }

  // An anchored node and what a copy of it weighs (the counts since it began).
  void remember(std::string const& name, Node const& n, Weight before) {
    anchors_[name] = n;
    weights_[name] = {total_.nodes - before.nodes, total_.bytes - before.bytes};
  }

  // One level of nesting, for as long as it lives.
  class Deeper {
   public:
    Deeper(Builder& b, Node const& n) : b_(b) {
      if (++b_.depth_ > kMaxDepth)
        throw InputError(
            {b_.source_, n.line_, n.column_},
            fmt::format("YAML nested deeper than {} levels here: a project file needs fewer than 10",
                        kMaxDepth));
    }
    ~Deeper() { --b_.depth_; }
    Deeper(Deeper const&) = delete;
    Deeper& operator=(Deeper const&) = delete;

   private:
    Builder& b_;
  };

  // Whether line `line` (0-based) has a tab before its first other character.
  [[nodiscard]] bool tab_indented(std::size_t line) const {
    std::size_t start = 0;
    for (std::size_t l = 0; l < line && start != std::string::npos; ++l) {
      start = text_.find('\n', start);
      if (start != std::string::npos) ++start;
    }
    if (start == std::string::npos) return false;
    for (std::size_t i = start; i < text_.size() && (text_[i] == ' ' || text_[i] == '\t'); ++i) {
      if (text_[i] == '\t') return true;
    }
    return false;
  }

  yaml_parser_t parser_{};
  std::string const& text_;
  std::string source_;
  std::map<std::string, Node> anchors_;
  std::map<std::string, Weight> weights_;
  Weight total_;
  int depth_ = 0;
};

Node parse(std::string const& text, std::string const& source_name) {
  Builder builder(text, source_name);
  return builder.document();
}

}  // namespace leverarm::io::yaml
