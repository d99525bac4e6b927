#include "latnav/core/AtomicFile.hpp"

#include <gtest/gtest.h>

#include <unistd.h>

#include <filesystem>
#include <string>

using latnav::core::readFile;
using latnav::core::writeFileAtomic;

namespace fs = std::filesystem;

namespace {

class AtomicFileTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("latnav_atomic_" + std::to_string(::getpid()) + "_" +
                                        ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  //! Files in the folder other than `except` (a temporary file left behind would show here).
  std::size_t otherFiles(const fs::path& folder, const std::string& except) const {
    std::size_t n = 0;
    for (const auto& e : fs::directory_iterator(folder))
      if (e.path().filename() != except) ++n;
    return n;
  }
  fs::path dir_;
};

}  // namespace

TEST_F(AtomicFileTest, WritesReplacesAndReadsBack) {
  const std::string path = (dir_ / "weights.yaml").string();
  ASSERT_TRUE(writeFileAtomic(path, "first\n"));
  EXPECT_EQ(readFile(path).value(), "first\n");
  ASSERT_TRUE(writeFileAtomic(path, std::string("second\0with a nul", 17)));
  EXPECT_EQ(readFile(path).value(), std::string("second\0with a nul", 17));
  ASSERT_TRUE(writeFileAtomic(path, ""));
  EXPECT_EQ(readFile(path).value(), "");
  EXPECT_EQ(otherFiles(dir_, "weights.yaml"), 0u);
}

TEST_F(AtomicFileTest, CreatesMissingFolders) {
  const fs::path path = dir_ / "a" / "b" / "out.csv";
  ASSERT_TRUE(writeFileAtomic(path.string(), "x,y\n"));
  EXPECT_EQ(readFile(path.string()).value(), "x,y\n");
}

TEST_F(AtomicFileTest, AFailedRenameLeavesTheOldTargetAndNoTemporaryFile) {
  // The target is a non-empty folder: the final rename fails, and what was there stays.
  const fs::path target = dir_ / "taken";
  fs::create_directories(target);
  ASSERT_TRUE(writeFileAtomic((target / "old.txt").string(), "old\n"));
  const auto s = writeFileAtomic(target.string(), "new\n");
  ASSERT_FALSE(s);
  EXPECT_NE(s.error().message.find("cannot rename to '" + target.string() + "'"), std::string::npos)
      << s.error().message;
  EXPECT_TRUE(fs::is_directory(target));
  EXPECT_EQ(readFile((target / "old.txt").string()).value(), "old\n");
  EXPECT_EQ(otherFiles(dir_, "taken"), 0u);
}

TEST_F(AtomicFileTest, ReadErrorsNameThePath) {
  const std::string path = (dir_ / "missing.txt").string();
  const auto r = readFile(path);
  ASSERT_FALSE(r);
  EXPECT_NE(r.error().message.find("cannot open '" + path + "'"), std::string::npos) << r.error().message;
}
