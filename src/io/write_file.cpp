// Reading inputs (a size limit, no FIFO waits, standard input as `-`) and writing outputs
// through a temporary file renamed into place, so that a failed run never leaves a half-written
// or lost file (docs/format.md, "Files").
#include "leverarm/io/write_file.hpp"

#include <fcntl.h>
#include <fmt/format.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <random>

#include "leverarm/core/error.hpp"
#include "leverarm/core/text.hpp"

namespace leverarm::io {

namespace {

namespace fs = std::filesystem;

std::string reason() { return std::strerror(errno); }

FileIdentity identity_of(struct stat const& st) {
  return {static_cast<std::uint64_t>(st.st_dev), static_cast<std::uint64_t>(st.st_ino)};
}

}  // namespace

std::optional<FileIdentity> identity_of_path(std::string const& path, char const* role) {
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0) return std::nullopt;
  FileIdentity id = identity_of(st);
  id.role = role;
  return id;
}

namespace {

// What a non-regular file is, in words.
char const* kind_of(mode_t mode) {
  if (S_ISDIR(mode)) return "a folder";
  if (S_ISCHR(mode)) return "a character device";
  if (S_ISBLK(mode)) return "a block device";
  if (S_ISFIFO(mode)) return "a FIFO (named pipe)";
  if (S_ISSOCK(mode)) return "a socket";
  return "not a regular file";
}

void write_all(int fd, std::string_view content, std::string const& name) {
  std::size_t done = 0;
  while (done < content.size()) {
    ssize_t const n = ::write(fd, content.data() + done, content.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0)
      throw Error(fmt::format("{}: writing failed: {}", name, n < 0 ? reason() : "nothing written"));
    done += static_cast<std::size_t>(n);
  }
}

// A file descriptor closed on every path.
class Descriptor {
 public:
  explicit Descriptor(int fd) : fd_(fd) {}
  Descriptor(Descriptor const&) = delete;
  Descriptor& operator=(Descriptor const&) = delete;
  ~Descriptor() {
    if (fd_ >= 0) ::close(fd_);
  }
  [[nodiscard]] int get() const { return fd_; }
  // Closes now, reporting what close() says (NFS and quotas report write errors here).
  bool close() {
    int const fd = fd_;
    fd_ = -1;
    return ::close(fd) == 0;
  }

 private:
  int fd_;
};

}  // namespace

InputText read_input(std::string const& path) {
  InputText in;
  bool const standard_input = path == "-";
  in.name = standard_input ? "standard input" : path;
  std::string const shown = printable(in.name, 0);
  if (path.empty()) throw Error("an empty file name; give a project file, or - for standard input");
  // O_NONBLOCK: opening a FIFO must not wait for a writer before it is refused.
  Descriptor fd(standard_input ? ::dup(0) : ::open(path.c_str(), O_RDONLY | O_CLOEXEC | O_NONBLOCK));
  if (fd.get() < 0)
    throw Error(fmt::format("{}: cannot open it: {}", shown, errno == ENOENT ? "no such file" : reason()));
  struct stat st {};
  if (::fstat(fd.get(), &st) != 0) throw Error(fmt::format("{}: cannot read it: {}", shown, reason()));
  if (!standard_input && !S_ISREG(st.st_mode))
    throw Error(fmt::format("{}: is {}, not a project file; give a file, or - to read standard input", shown,
                            kind_of(st.st_mode)));
  if (S_ISREG(st.st_mode)) {
    in.identity = identity_of(st);
    if (static_cast<std::uint64_t>(st.st_size) > kMaxInputBytes)
      throw Error(fmt::format("{}: {:.1f} MiB is more than a project file may have ({} MiB, docs/format.md)",
                              shown, static_cast<double>(st.st_size) / (1 << 20), kMaxInputBytes >> 20));
  }
  if (!standard_input) ::fcntl(fd.get(), F_SETFL, 0);  // blocking reads from here on
  char buffer[1 << 16];
  for (;;) {
    ssize_t const n = ::read(fd.get(), buffer, sizeof buffer);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) throw Error(fmt::format("{}: reading failed: {}", shown, reason()));
    if (n == 0) break;
    in.text.append(buffer, static_cast<std::size_t>(n));
    if (in.text.size() > kMaxInputBytes)
      throw Error(fmt::format("{}: more than {} MiB, the most a project file may have (docs/format.md)",
                              shown, kMaxInputBytes >> 20));
  }
  return in;
}

OutputFile OutputFile::check(std::string const& path, std::vector<FileIdentity> const& inputs,
                             std::string const& example) {
  OutputFile out;
  out.requested_ = path;
  out.inputs_ = inputs;
  // The names of the already-open standard output: written to the descriptor, as `-` is (through
  // the link, a pipe's /proc name "pipe:[N]" is no file to open).
  if (path == "-" || path == "/dev/stdout" || path == "/dev/fd/1" || path == "/proc/self/fd/1") {
    out.kind_ = Kind::standard_output;
    return out;
  }
  std::string const shown = printable(path, 0);
  if (path.empty()) throw Error("an empty output file name; give a file name, or - for standard output");
  // Follow symlinks to the file that would really be written.
  fs::path resolved = path;
  for (int hops = 0;; ++hops) {
    struct stat link {};
    if (::lstat(resolved.c_str(), &link) != 0 || !S_ISLNK(link.st_mode)) break;
    if (hops == 40) throw Error(fmt::format("{}: too many levels of symbolic links", shown));
    std::error_code error;
    fs::path const target = fs::read_symlink(resolved, error);
    if (error) throw Error(fmt::format("{}: cannot read the link: {}", shown, error.message()));
    resolved = target.is_absolute() ? target : resolved.parent_path() / target;
  }
  out.resolved_ = resolved;
  std::string const via = resolved == fs::path(path)
                              ? ""
                              : fmt::format(" (the link's target {})", printable(resolved.string(), 0));
  struct stat st {};
  if (::stat(resolved.c_str(), &st) == 0) {
    FileIdentity const id = identity_of(st);
    for (FileIdentity const& input : inputs) {
      if (input == id)
        throw Error(
            fmt::format("{}{}: is {}; writing there would destroy it. Give the output "
                        "another name (e.g. {})",
                        shown, via, input.role, example));
    }
    if (S_ISDIR(st.st_mode))
      throw Error(fmt::format("{}{}: is a folder; give a file name inside it (e.g. {})", shown, via,
                              printable((fs::path(path) / example).string(), 0)));
    if (S_ISBLK(st.st_mode) || S_ISSOCK(st.st_mode))
      throw Error(fmt::format("{}{}: is {}; leverarm writes only files, character devices and pipes", shown,
                              via, kind_of(st.st_mode)));
    out.kind_ = S_ISREG(st.st_mode) ? Kind::regular : Kind::stream;
    return out;
  }
  if (errno != ENOENT) throw Error(fmt::format("{}{}: {}", shown, via, reason()));
  fs::path const folder = resolved.parent_path().empty() ? fs::path(".") : resolved.parent_path();
  struct stat dir {};
  if (::stat(folder.c_str(), &dir) != 0 || !S_ISDIR(dir.st_mode))
    throw Error(fmt::format("{}{}: the folder {} does not exist; create it first", shown, via,
                            printable(folder.string(), 0)));
  out.kind_ = Kind::regular;
  return out;
}

void OutputFile::write(std::string const& content) const { stage(content).commit(); }

void OutputFile::write(
    std::function<void(std::function<void(std::string_view)> const& sink)> const& produce) const {
  stage(produce).commit();
}

StagedOutput OutputFile::stage(std::string const& content) const {
  return stage([&](std::function<void(std::string_view)> const& sink) { sink(content); });
}

bool OutputFile::same_file_as(OutputFile const& other) const {
  if (kind_ == Kind::standard_output || other.kind_ == Kind::standard_output) return kind_ == other.kind_;
  struct stat a {
  }, b{};
  bool const a_exists = ::stat(resolved_.c_str(), &a) == 0,
             b_exists = ::stat(other.resolved_.c_str(), &b) == 0;
  if (a_exists && b_exists) return identity_of(a) == identity_of(b) && !S_ISCHR(a.st_mode);
  // Absolute first: weakly_canonical leaves a relative path that does not exist relative, so that
  // "out.json" and "./out.json" (or "sub/../out.json") compared unequal.
  std::error_code ea, eb, ca, cb;
  fs::path const pa = fs::weakly_canonical(fs::absolute(resolved_, ca), ea);
  fs::path const pb = fs::weakly_canonical(fs::absolute(other.resolved_, cb), eb);
  return !ea && !eb && !ca && !cb && pa.lexically_normal() == pb.lexically_normal();
}

StagedOutput::StagedOutput(StagedOutput&& other) noexcept
    : temporary_(std::move(other.temporary_)),
      target_(std::move(other.target_)),
      shown_(std::move(other.shown_)) {
  other.temporary_.clear();
}

StagedOutput& StagedOutput::operator=(StagedOutput&& other) noexcept {
  if (this != &other) {
    std::error_code ignored;
    if (!temporary_.empty()) fs::remove(temporary_, ignored);
    temporary_ = std::move(other.temporary_);
    target_ = std::move(other.target_);
    shown_ = std::move(other.shown_);
    other.temporary_.clear();
  }
  return *this;
}

StagedOutput::~StagedOutput() {
  std::error_code ignored;
  if (!temporary_.empty()) fs::remove(temporary_, ignored);
}

void StagedOutput::commit() {
  if (temporary_.empty()) return;
  if (::rename(temporary_.c_str(), target_.c_str()) != 0) {
    std::string const why = reason();
    std::error_code ignored;
    fs::remove(temporary_, ignored);
    temporary_.clear();
    throw Error(fmt::format("{}: cannot replace it: {}; the file was not changed", shown_, why));
  }
  temporary_.clear();
}

StagedOutput OutputFile::stage(
    std::function<void(std::function<void(std::string_view)> const& sink)> const& produce) const {
  std::string const shown = standard_output() ? "standard output" : printable(requested_, 0);
  if (kind_ == Kind::standard_output) {
    produce([&](std::string_view piece) { write_all(STDOUT_FILENO, piece, shown); });
    return {};
  }
  if (kind_ == Kind::stream) {
    Descriptor fd(::open(resolved_.c_str(), O_WRONLY | O_CLOEXEC | O_NOCTTY));
    if (fd.get() < 0) throw Error(fmt::format("{}: cannot open it for writing: {}", shown, reason()));
    produce([&](std::string_view piece) { write_all(fd.get(), piece, shown); });
    if (!fd.close()) throw Error(fmt::format("{}: writing failed: {}", shown, reason()));
    return {};
  }
  // A regular file: a unique temporary file in the same folder (so the rename cannot cross file
  // systems), written, synced, given the replaced file's permissions, then renamed over it.
  fs::path const folder = resolved_.parent_path().empty() ? fs::path(".") : resolved_.parent_path();
  std::random_device entropy;
  fs::path temporary;
  int raw = -1;
  for (int attempt = 0; attempt < 100 && raw < 0; ++attempt) {
    // Short, whatever the target's name: a 250-character name still has room for it.
    temporary = folder / fmt::format(".leverarm-{}-{:08x}.tmp", ::getpid(), entropy());
    raw = ::open(temporary.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0666);
    if (raw < 0 && errno != EEXIST)
      throw Error(
          fmt::format("{}: cannot create a file in {}: {}", shown, printable(folder.string(), 0), reason()));
  }
  if (raw < 0) throw Error(fmt::format("{}: cannot create a temporary file in {}", shown, folder.string()));
  Descriptor fd(raw);
  auto fail = [&](std::string const& what) {
    std::error_code ignored;
    fs::remove(temporary, ignored);
    throw Error(fmt::format("{}: {}; the file was not changed", shown, what));
  };
  try {
    produce([&](std::string_view piece) { write_all(fd.get(), piece, shown); });
  } catch (Error const&) {
    fail(fmt::format("writing failed: {}", reason()));
  } catch (...) {  // the text could not be formed (out of memory): no half-written file either
    std::error_code ignored;
    fs::remove(temporary, ignored);
    throw;
  }
  struct stat st {};
  if (::stat(resolved_.c_str(), &st) == 0 && S_ISREG(st.st_mode)) {
    for (FileIdentity const& input : inputs_) {
      if (input == identity_of(st)) fail("it is the input file");
    }
    ::fchmod(fd.get(), st.st_mode & 07777);
  }
  if (::fsync(fd.get()) != 0) fail(fmt::format("writing failed: {}", reason()));
  if (!fd.close()) fail(fmt::format("writing failed: {}", reason()));
  StagedOutput staged;
  staged.temporary_ = temporary;
  staged.target_ = resolved_;
  staged.shown_ = shown;
  return staged;
}

void write_file_atomically(std::filesystem::path const& path, std::string const& content) {
  OutputFile::check(path.string(), {}).write(content);
}

}  // namespace leverarm::io
