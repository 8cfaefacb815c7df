// Test support: runs the built `semloc` binary (or any command) and captures
// its exit code, standard output and standard error, so that CLI tests check
// what a user would see.
#pragma once

#include <string>
#include <vector>

namespace semloc::testing {

struct ProcessResult {
  int exit_code = -1;  // -1 when the process did not exit normally
  std::string out;
  std::string err;
};

// Runs `program` with `args`; `input` is written to its standard input.
ProcessResult RunProcess(const std::string& program, const std::vector<std::string>& args,
                         const std::string& input = "");

// Runs the semloc binary built alongside the tests.
ProcessResult RunSemloc(const std::vector<std::string>& args, const std::string& input = "");

// A fresh empty directory under the system temp dir, removed by the caller
// when it wants (tests leave it for inspection on failure).
std::string MakeTempDir(const std::string& prefix);

// Path of a file in the source tree ("data/maps/x.json" -> absolute).
std::string SourcePath(const std::string& relative);

// Writes `text` to `path`, creating parent directories.
void WriteFile(const std::string& path, const std::string& text);

// A copy of the source tree's rules/ and ontology/ in a fresh temp dir, with
// the first `from` in rules/<file> replaced by `to` (a rule set edited by a
// user; an empty `from`: the whole file); returns the copy's rules folder.
// Throws when `from` is not there.
std::string EditedRules(const std::string& file, const std::string& from, const std::string& to);

// Names of the files in `dir` that an interrupted or failed OutputFile would
// leave ("<name>.tmp.<suffix>", common/output_file.h); empty when none.
std::vector<std::string> LeftoverTemporaries(const std::string& dir);

}  // namespace semloc::testing
