#include "common/output_file.h"

#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "common/error.h"

namespace semloc {
namespace {

namespace fs = std::filesystem;

class OutputFileTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::path(::testing::TempDir()) /
           ("semloc_output_file_" +
            std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  static std::string Read(const fs::path& p) {
    std::ifstream in(p, std::ios::binary);
    std::ostringstream s;
    s << in.rdbuf();
    return s.str();
  }
  // The names in the directory, sorted: what a run left behind (a
  // temporary would show as "<name>.tmp.<suffix>").
  std::vector<std::string> Entries() const {
    std::vector<std::string> names;
    for (const fs::directory_entry& e : fs::directory_iterator(dir_))
      names.push_back(e.path().filename().string());
    std::sort(names.begin(), names.end());
    return names;
  }
  fs::path dir_;
};

TEST_F(OutputFileTest, CommitMovesTheTextOntoThePath) {
  const std::string path = (dir_ / "out.csv").string();
  {
    OutputFile file(path);
    file.stream() << "a,b\n1,2\n";
    EXPECT_FALSE(fs::exists(path));  // nothing at the target before Commit
    file.Commit();
  }
  EXPECT_EQ(Read(path), "a,b\n1,2\n");
  EXPECT_EQ(Entries(), std::vector<std::string>{"out.csv"});
  WriteOutputFile(path, "replaced\n");
  EXPECT_EQ(Read(path), "replaced\n");
}

TEST_F(OutputFileTest, AFailedRunLeavesNoPartialFileAndTheOldOneAsItWas) {
  const std::string fresh = (dir_ / "fresh.csv").string();
  const std::string old = (dir_ / "old.csv").string();
  WriteOutputFile(old, "previous run\n");
  try {
    OutputFile a(fresh), b(old);
    a.stream() << "half a row";
    b.stream() << "half a row";
    throw Error(Error::Kind::kInput, "bad record");
  } catch (const Error&) {
  }
  EXPECT_FALSE(fs::exists(fresh));
  EXPECT_EQ(Entries(), std::vector<std::string>{"old.csv"});  // no temporary left
  EXPECT_EQ(Read(old), "previous run\n");
}

TEST_F(OutputFileTest, AnUnwritablePathIsAnInputErrorBeforeAnyWork) {
  const std::string path = (dir_ / "no" / "such" / "dir" / "out.csv").string();
  try {
    OutputFile file(path);
    FAIL() << "opened " << path;
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), Error::Kind::kInput);
    EXPECT_EQ(std::string(e.what()),
              path + ": cannot create the output file: No such file or directory");
  }
}

TEST_F(OutputFileTest, ADirectoryNotWritableIsAnInputErrorNamingThePath) {
  if (geteuid() == 0) GTEST_SKIP() << "root writes into any directory";
  const fs::path locked = dir_ / "locked";
  fs::create_directories(locked);
  fs::permissions(locked, fs::perms::owner_read | fs::perms::owner_exec);
  const std::string path = (locked / "out.csv").string();
  try {
    OutputFile file(path);
    FAIL() << "opened " << path;
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), Error::Kind::kInput);
    EXPECT_EQ(std::string(e.what()), path + ": cannot create the output file: Permission denied");
  }
  fs::permissions(locked, fs::perms::owner_all);
}

// Two writers of one path at once (two runs given the same --out) each have
// their own temporary: neither truncates nor renames away the other's, and
// the later Commit() wins. With one fixed "<path>.tmp" the second writer
// truncated the first's file and its own Commit() found nothing to rename.
TEST_F(OutputFileTest, TwoWritersOfOnePathDoNotShareATemporary) {
  const std::string path = (dir_ / "out.csv").string();
  {
    OutputFile a(path), b(path);
    a.stream() << "written by a\n";
    b.stream() << "written by b\n";
    EXPECT_EQ(Entries().size(), 2u);  // two temporaries, nothing at the path
    EXPECT_FALSE(fs::exists(path));
    a.Commit();
    EXPECT_EQ(Read(path), "written by a\n");
    b.Commit();
  }
  EXPECT_EQ(Read(path), "written by b\n");
  EXPECT_EQ(Entries(), std::vector<std::string>{"out.csv"});
  {
    OutputFile c(path), d(path);
    c.stream() << "c";
    d.stream() << "d, which fails";
    c.Commit();
  }  // d is dropped: its temporary goes, c's file stays
  EXPECT_EQ(Read(path), "c");
  EXPECT_EQ(Entries(), std::vector<std::string>{"out.csv"});
}

// The committed file has the permissions of an ordinary new file (0666 less
// the umask), not the 0600 of a mkstemp temporary.
TEST_F(OutputFileTest, TheFileHasTheUmasksPermissions) {
  const std::string path = (dir_ / "out.csv").string();
  for (mode_t mask : {mode_t{022}, mode_t{077}, mode_t{002}}) {
    fs::remove(path);  // a new file each time (a replaced one keeps its mode)
    mode_t previous = umask(mask);
    WriteOutputFile(path, "x\n");
    umask(previous);
    struct stat st {};
    ASSERT_EQ(stat(path.c_str(), &st), 0);
    EXPECT_EQ(st.st_mode & 0777, 0666 & ~mask) << "umask " << std::oct << mask;
  }
}

TEST_F(OutputFileTest, AReplacedFileKeepsItsPermissions) {
  const std::string path = (dir_ / "tool.sh").string();
  WriteOutputFile(path, "echo old\n");
  ASSERT_EQ(chmod(path.c_str(), 0750), 0);
  WriteOutputFile(path, "echo new\n");
  struct stat st {};
  ASSERT_EQ(stat(path.c_str(), &st), 0);
  EXPECT_EQ(st.st_mode & 07777, 0750u);
  EXPECT_EQ(Read(path), "echo new\n");
}

TEST_F(OutputFileTest, ASymbolicLinkIsWrittenThrough) {
  fs::create_directories(dir_ / "real");
  const fs::path real = dir_ / "real" / "rules.dl";
  WriteOutputFile(real.string(), "old\n");
  const fs::path link = dir_ / "rules.dl";
  fs::create_symlink(fs::path("real") / "rules.dl", link);
  WriteOutputFile(link.string(), "new\n");
  EXPECT_TRUE(fs::is_symlink(link));
  EXPECT_EQ(Read(real), "new\n");
  EXPECT_EQ(Entries(), (std::vector<std::string>{"real", "rules.dl"}));
  // A dangling link is replaced by the file.
  const fs::path dangling = dir_ / "gone.dl";
  fs::create_symlink(dir_ / "missing" / "gone.dl", dangling);
  WriteOutputFile(dangling.string(), "x\n");
  EXPECT_FALSE(fs::is_symlink(dangling));
  EXPECT_EQ(Read(dangling), "x\n");
}

}  // namespace
}  // namespace semloc
