// Fuzz target: a detection log (`semloc localize --log`, `semloc filter`):
// the bytes are written to a scratch file and read back by the same reader
// the commands use; a log it accepts must write out and read back equal.
#include <string>
#include <vector>

#include "fuzz_target.h"
#include "log/detection_log.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static const semloc::fuzz::ScratchDir scratch;
  const std::string path = scratch.Write("log.jsonl", semloc::fuzz::AsText(data, size));
  std::vector<semloc::log::Frame> frames;
  bool read = false;
  semloc::fuzz::ExpectOnlyInputErrors([&] {
    frames = semloc::log::ReadDetectionLog(path);
    read = true;
  });
  if (!read) return 0;
  std::string written;
  for (const auto& frame : frames) written += semloc::log::FrameToJson(frame).dump() + "\n";
  scratch.Write("log.jsonl", written);
  std::vector<semloc::log::Frame> again;
  try {
    again = semloc::log::ReadDetectionLog(path);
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
