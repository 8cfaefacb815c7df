#include "common/output_file.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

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
  EXPECT_FALSE(fs::exists(path + ".tmp"));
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
  EXPECT_FALSE(fs::exists(fresh + ".tmp"));
  EXPECT_FALSE(fs::exists(old + ".tmp"));
  EXPECT_EQ(Read(old), "previous run\n");
}

TEST_F(OutputFileTest, AnUnwritablePathIsAnInputErrorBeforeAnyWork) {
  const std::string path = (dir_ / "no" / "such" / "dir" / "out.csv").string();
  try {
    OutputFile file(path);
    FAIL() << "opened " << path;
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), Error::Kind::kInput);
    EXPECT_EQ(std::string(e.what()), path + ": cannot create the output file");
  }
}

}  // namespace
}  // namespace semloc
