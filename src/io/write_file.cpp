#include "leverarm/io/write_file.hpp"

#include <fmt/format.h>

#include <fstream>
#include <system_error>

#include "leverarm/core/error.hpp"

namespace leverarm::io {

void write_file_atomically(std::filesystem::path const& path, std::string const& content) {
  std::filesystem::path temporary = path;
  temporary += ".leverarm-tmp";
  {
    std::ofstream out(temporary, std::ios::binary | std::ios::trunc);
    if (!out)
      throw Error(
          fmt::format("{}: cannot write here (check the folder exists and is writable)", path.string()));
    out << content;
    out.flush();
    if (!out) {
      std::error_code ignored;
      std::filesystem::remove(temporary, ignored);
      throw Error(fmt::format("{}: writing failed (disk full?)", path.string()));
    }
  }
  std::error_code error;
  std::filesystem::rename(temporary, path, error);
  if (error) {
    std::error_code ignored;
    std::filesystem::remove(temporary, ignored);
    throw Error(fmt::format("{}: cannot replace the file: {}", path.string(), error.message()));
  }
}

}  // namespace leverarm::io
