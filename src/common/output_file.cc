#include "common/output_file.h"

#include <cstdio>
#include <filesystem>
#include <system_error>
#include <utility>

#include "common/error.h"

namespace semloc {

OutputFile::OutputFile(std::string path) : path_(std::move(path)), temporary_(path_ + ".tmp") {
  out_.open(temporary_, std::ios::binary | std::ios::trunc);
  if (!out_) ThrowInput(path_ + ": cannot create the output file");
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
