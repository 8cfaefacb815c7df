#include "common/output_file.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <optional>
#include <random>
#include <system_error>
#include <utility>

#include "common/error.h"

namespace semloc {
namespace {

// Creates a new file "<path>.tmp.<6 random letters or digits>" with O_EXCL
// and mode 0666 (the kernel applies the umask, as for any new file: mkstemp
// would make it 0600), or exactly `keep_mode` when set, and returns its name;
// an existing name is retried. Throws Error(kInput) naming `shown` when the
// directory refuses it.
std::string CreateTemporary(const std::string& path, const std::string& shown,
                            std::optional<mode_t> keep_mode) {
  static constexpr char kLetters[] =
      "abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ0123456789";
  // A generator of this call's own (no state shared between calls or
  // threads); the names need not be reproducible, only unlikely to meet.
  std::random_device device;
  std::seed_seq seed{device(), device(), static_cast<unsigned>(getpid())};
  std::mt19937_64 random(seed);
  std::uniform_int_distribution<size_t> letter(0, sizeof kLetters - 2);
  int error = EEXIST;
  for (int attempt = 0; attempt < 100 && error == EEXIST; ++attempt) {
    std::string name = path + ".tmp.";
    for (int i = 0; i < 6; ++i) name += kLetters[letter(random)];
    int fd = ::open(name.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0666);
    if (fd >= 0) {
      // Best effort: a file system without modes (vfat) keeps its default.
      if (keep_mode) (void)::fchmod(fd, *keep_mode);
      ::close(fd);
      return name;
    }
    error = errno;
  }
  ThrowInput(shown + ": cannot create the output file: " + std::strerror(error));
}

// The file a write to `path` replaces: the file a symbolic link names (a
// dangling link is itself replaced), else `path`.
std::string ResolvedTarget(const std::string& path) {
  std::error_code ec;
  if (!std::filesystem::is_symlink(path, ec)) return path;
  std::filesystem::path resolved = std::filesystem::canonical(path, ec);
  return ec ? path : resolved.string();
}

// The permission bits of the regular file at `path`, if there is one.
std::optional<mode_t> ExistingMode(const std::string& path) {
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0 || !S_ISREG(st.st_mode)) return std::nullopt;
  return st.st_mode & 07777;
}

}  // namespace

OutputFile::OutputFile(std::string path)
    : path_(std::move(path)),
      target_(ResolvedTarget(path_)),
      temporary_(CreateTemporary(target_, path_, ExistingMode(target_))) {
  out_.open(temporary_, std::ios::binary | std::ios::trunc);
  if (!out_) {
    std::remove(temporary_.c_str());
    ThrowInput(path_ + ": cannot create the output file: cannot open " + temporary_);
  }
}

OutputFile::~OutputFile() {
  if (committed_) return;
  out_.close();
  std::remove(temporary_.c_str());
}

void OutputFile::Commit() {
  out_.close();
  if (!out_) ThrowRuntime(path_ + ": write failed");
  std::error_code ec;
  std::filesystem::rename(temporary_, target_, ec);
  if (ec) ThrowRuntime(path_ + ": cannot write: " + ec.message());
  committed_ = true;
}

void WriteOutputFile(const std::string& path, const std::string& text) {
  OutputFile file(path);
  file.stream() << text;
  file.Commit();
}

}  // namespace semloc
