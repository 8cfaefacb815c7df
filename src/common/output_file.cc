#include "common/output_file.h"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <random>
#include <system_error>
#include <utility>

#include "common/error.h"

namespace semloc {
namespace {

// Creates a new file "<path>.tmp.<6 random letters or digits>" with O_EXCL
// and mode 0666 (the kernel applies the umask, as for any new file: mkstemp
// would make it 0600) and returns its name; an existing name is retried.
// Throws Error(kInput) naming `path` when the directory refuses it.
std::string CreateTemporary(const std::string& path) {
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
      ::close(fd);
      return name;
    }
    error = errno;
  }
  ThrowInput(path + ": cannot create the output file: " + std::strerror(error));
}

}  // namespace

OutputFile::OutputFile(std::string path)
    : path_(std::move(path)), temporary_(CreateTemporary(path_)) {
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
  std::filesystem::rename(temporary_, path_, ec);
  if (ec) ThrowRuntime(path_ + ": cannot write: " + ec.message());
  committed_ = true;
}

void WriteOutputFile(const std::string& path, const std::string& text) {
  OutputFile file(path);
  file.stream() << text;
  file.Commit();
}

}  // namespace semloc
