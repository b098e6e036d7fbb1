// Writing output files (io/write_file.hpp): whole or not at all.
#include "leverarm/io/write_file.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "leverarm/core/error.hpp"

namespace leverarm {
namespace {

// Output files are whole or absent: a write into a missing folder fails with a message naming
// the file and leaves nothing behind; a successful one replaces the old content entirely.
TEST(Output, FilesAreWrittenWholeOrNotAtAll) {
  namespace fs = std::filesystem;
  fs::path const dir = fs::temp_directory_path() / ("leverarm-write-" + std::to_string(::getpid()));
  fs::create_directories(dir);
  fs::path const target = dir / "result.json";
  io::write_file_atomically(target, std::string(10000, 'a'));
  io::write_file_atomically(target, "short");
  std::ifstream in(target);
  std::string content((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_EQ(content, "short");
  fs::path const missing = dir / "no-such-folder" / "out.json";
  try {
    io::write_file_atomically(missing, "x");
    ADD_FAILURE() << "expected an Error";
  } catch (Error const& e) {
    EXPECT_NE(std::string(e.what()).find(missing.string()), std::string::npos) << e.what();
  }
  for (auto const& entry : fs::directory_iterator(dir)) EXPECT_EQ(entry.path().filename(), "result.json");
  fs::remove_all(dir);
}

}  // namespace
}  // namespace leverarm
