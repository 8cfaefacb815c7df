// Fuzz targets: each *_fuzz.cc defines LLVMFuzzerTestOneInput() for one
// input format that semloc reads from users (rule programs, queries, facts,
// maps, beliefs, detection logs, rule test files).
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

}  // namespace semloc::fuzz
