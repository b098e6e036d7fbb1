#pragma once
// Reading test files and messages: a file's whole text, the message a call throws, the numbers
// in a text.
#include <fstream>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

#include "leverarm/core/error.hpp"

namespace leverarm::test {

inline std::string slurp(std::string const& path) {
  std::ifstream in(path);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

std::string error_of(auto&& f) {
  try {
    f();
  } catch (Error const& e) {
    return e.what();
  }
  return "(no error)";
}

// Every number in `text`, in order.
inline std::vector<double> numbers(std::string const& text) {
  std::vector<double> out;
  std::regex const number(R"([-+]?[0-9]+(\.[0-9]+)?)");
  for (auto it = std::sregex_iterator(text.begin(), text.end(), number); it != std::sregex_iterator(); ++it)
    out.push_back(std::stod(it->str()));
  return out;
}

}  // namespace leverarm::test
