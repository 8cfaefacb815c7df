// OutputFile: an output file that is written in full or not at all. The
// writes go to a temporary file beside the target, "<path>.tmp.<suffix>"
// with a suffix no other writer holds (created with O_EXCL, so two runs
// writing the same path at once do not share a temporary); Commit() checks
// the stream and renames the temporary onto the target, so of two such runs
// the later Commit() wins and neither sees the other's bytes. An OutputFile
// destroyed without Commit() — the run threw half way — removes its
// temporary, so a failed run leaves no partial file that looks complete
// (and a file already at the target is left as it was). Nothing is at the
// target before Commit().
//
// A new file gets mode 0666 less the umask (and the directory's default
// ACL), as an ordinary new file, not mkstemp's 0600. A regular file replaced
// at the target keeps its permission bits, and a symbolic link at the target
// is written through (the file it names is replaced, the link stays), as an
// editor saving in place would: `semloc rules fmt` rewrites rule files so.
//
// The constructor creates the temporary at once, so a path that cannot be
// written fails before the work: Error(kInput) "<path>: cannot create the
// output file: <reason>" (a missing directory, one not writable). A failed
// write or rename is Error(kRuntime) "<path>: write failed" /
// "<path>: cannot write: <reason>".
#pragma once

#include <fstream>
#include <ostream>
#include <string>

namespace semloc {

class OutputFile {
 public:
  explicit OutputFile(std::string path);
  ~OutputFile();
  OutputFile(const OutputFile&) = delete;
  OutputFile& operator=(const OutputFile&) = delete;

  const std::string& path() const { return path_; }
  std::ostream& stream() { return out_; }
  // Closes the temporary and moves it onto path() (see the header comment).
  void Commit();

 private:
  std::string path_;       // as given, for messages
  std::string target_;     // what Commit() replaces: path_ with a symlink resolved
  std::string temporary_;  // "<target_>.tmp.<suffix>", beside target_
  std::ofstream out_;
  bool committed_ = false;
};

// Writes `text` to `path` through an OutputFile.
void WriteOutputFile(const std::string& path, const std::string& text);

}  // namespace semloc
