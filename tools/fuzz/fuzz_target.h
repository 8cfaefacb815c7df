// Fuzz targets: each *_fuzz.cc defines LLVMFuzzerTestOneInput() for one
// input that semloc takes from users (rule programs, queries, facts, rule
// test files, maps, beliefs, detection logs, MRCLAM datasets, Turtle, camera
// files, object models, training sidecars, image lists, and the service's
// requests).
//
// Contract of every target: any byte string is handed to the parser the
// commands use; the only failure a target accepts is semloc::Error of kind
// kInput or kLimit (a clear message for bad input, or a configured limit).
// Anything else — another exception, Error(kRuntime) (semloc's "a bug"
// kind), a crash, a sanitizer report, a broken round-trip property a target
// checks — aborts, which libFuzzer reports with the input that caused it.
//
// Built two ways (tools/fuzz/CMakeLists.txt): with SEMLOC_FUZZ=ON and clang
// against libFuzzer, to search; otherwise against replay_main.cc, which runs
// the target over files, so that ctest replays the seed inputs and every
// input a search once found (tools/fuzz/regressions/<target>/) in every
// build, the sanitizer preset included.
#pragma once

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <filesystem>
#include <fstream>
#include <string>
#include <string_view>

#include "common/error.h"

namespace semloc::fuzz {

inline std::string_view AsText(const uint8_t* data, size_t size) {
  return {reinterpret_cast<const char*>(data), size};
}

[[noreturn]] inline void Fail(const char* what) {
  std::fprintf(stderr, "fuzz target failed: %s\n", what);
  std::abort();
}

// Runs `body`; returns normally when it succeeds or throws an Error of an
// accepted kind, aborts on anything else.
template <typename Body>
void ExpectOnlyInputErrors(Body&& body) {
  try {
    body();
  } catch (const Error& e) {
    if (e.kind() == Error::Kind::kRuntime) Fail(e.what());
  } catch (const std::exception& e) {
    Fail(e.what());
  }
}

// A scratch folder for the targets whose reader takes a path: made under
// TMPDIR (else /tmp) when constructed, removed with everything in it when
// destroyed.
class ScratchDir {
 public:
  ScratchDir() {  // mkdtemp: POSIX, in <cstdlib> (stdlib.h)
    const char* tmp = std::getenv("TMPDIR");
    std::string pattern =
        std::string(tmp != nullptr && *tmp != '\0' ? tmp : "/tmp") + "/semloc_fuzz_XXXXXX";
    if (mkdtemp(pattern.data()) == nullptr) Fail("cannot create a scratch folder");
    path_ = pattern;
  }
  ~ScratchDir() {
    std::error_code ignored;
    std::filesystem::remove_all(path_, ignored);
  }
  ScratchDir(const ScratchDir&) = delete;
  ScratchDir& operator=(const ScratchDir&) = delete;

  const std::string& path() const { return path_; }
  // Writes `bytes` to the file `name` in the folder (replacing it); returns its path.
  std::string Write(const std::string& name, std::string_view bytes) const {
    const std::string file = path_ + "/" + name;
    std::ofstream out(file, std::ios::binary | std::ios::trunc);
    out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
    if (!out) Fail("cannot write a scratch file");
    return file;
  }

 private:
  std::string path_;
};

}  // namespace semloc::fuzz
