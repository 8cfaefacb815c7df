// Fuzz target: a detection log (`semloc localize --log`, `semloc filter`):
// the bytes are written to a scratch file and read back by the same reader
// the commands use; a log it accepts must write out and read back equal.
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <string>
#include <vector>

#include "fuzz_target.h"
#include "log/detection_log.h"

namespace {

// One scratch file per process (TMPDIR, else /tmp), removed at exit.
class ScratchFile {
 public:
  ScratchFile() {
    const char* dir = std::getenv("TMPDIR");
    path_ = std::string(dir != nullptr && *dir != '\0' ? dir : "/tmp") + "/semloc_fuzz_log_XXXXXX";
    const int fd = mkstemp(path_.data());
    if (fd < 0) semloc::fuzz::Fail("cannot create a scratch file");
    close(fd);
  }
  ~ScratchFile() { std::remove(path_.c_str()); }
  void Write(std::string_view bytes) const {
    std::ofstream out(path_, std::ios::binary | std::ios::trunc);
    out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
    if (!out) semloc::fuzz::Fail("cannot write the scratch file");
  }
  const std::string& path() const { return path_; }

 private:
  std::string path_;
};

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static const ScratchFile scratch;
  scratch.Write(semloc::fuzz::AsText(data, size));
  std::vector<semloc::log::Frame> frames;
  bool read = false;
  semloc::fuzz::ExpectOnlyInputErrors([&] {
    frames = semloc::log::ReadDetectionLog(scratch.path());
    read = true;
  });
  if (!read) return 0;
  std::string written;
  for (const auto& frame : frames) written += semloc::log::FrameToJson(frame).dump() + "\n";
  scratch.Write(written);
  std::vector<semloc::log::Frame> again;
  try {
    again = semloc::log::ReadDetectionLog(scratch.path());
  } catch (const std::exception& e) {
    semloc::fuzz::Fail(e.what());
  }
  if (again.size() != frames.size()) semloc::fuzz::Fail("a log read back with other frames");
  for (size_t i = 0; i < frames.size(); ++i) {
    if (semloc::log::FrameToJson(again[i]) != semloc::log::FrameToJson(frames[i])) {
      semloc::fuzz::Fail("a frame read back differently");
    }
  }
  return 0;
}
