#include "latnav/core/Trajectory.hpp"

#include <gtest/gtest.h>

#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <string>

#include "latnav/core/AtomicFile.hpp"
#include "latnav/core/Pose2.hpp"

using latnav::core::parseTrajectoryCsv;
using latnav::core::readTrajectoryCsv;

namespace fs = std::filesystem;

TEST(Trajectory, ReadsAFileWrittenToDisk) {
  const fs::path dir = fs::temp_directory_path() / ("latnav_trajectory_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const std::string path = (dir / "drive.csv").string();
  ASSERT_TRUE(latnav::core::writeFileAtomic(path, "t,x,y,theta\n0,1.5,-2,0.25\n0.5,2,-2,0\n1,2.5,-1.75,-3.1\n"));
  auto t = readTrajectoryCsv(path);
  ASSERT_TRUE(t) << t.error().message;
  ASSERT_EQ(t->poses.size(), 3u);
  ASSERT_EQ(t->times.size(), 3u);
  EXPECT_TRUE(t->hasTheta);
  EXPECT_DOUBLE_EQ(t->times[1], 0.5);
  EXPECT_DOUBLE_EQ(t->poses[0].x, 1.5);
  EXPECT_DOUBLE_EQ(t->poses[0].y, -2.0);
  EXPECT_DOUBLE_EQ(t->poses[0].theta, 0.25);
  EXPECT_DOUBLE_EQ(t->poses[2].y, -1.75);
  EXPECT_DOUBLE_EQ(t->poses[2].theta, -3.1);
  fs::remove_all(dir);
  const auto missing = readTrajectoryCsv(path);
  ASSERT_FALSE(missing);
  EXPECT_NE(missing.error().message.find(path), std::string::npos) << missing.error().message;
}

TEST(Trajectory, ColumnsInAnyOrderExtraColumnsCommentsAndBlankLines) {
  auto t = parseTrajectoryCsv("# a drive\n\ny,speed,x\n1,9,2\n\n# pause\n3,9,4\n", "d.csv");
  ASSERT_TRUE(t) << t.error().message;
  ASSERT_EQ(t->poses.size(), 2u);
  EXPECT_TRUE(t->times.empty());
  EXPECT_FALSE(t->hasTheta);
  EXPECT_DOUBLE_EQ(t->poses[0].x, 2.0);
  EXPECT_DOUBLE_EQ(t->poses[0].y, 1.0);
  EXPECT_DOUBLE_EQ(t->poses[1].x, 4.0);
  // Without a theta column headings follow the path: from (2, 1) to (4, 3) is 45 degrees.
  EXPECT_NEAR(t->poses[0].theta, latnav::core::kPi / 4, 1e-12);
  EXPECT_NEAR(t->poses[1].theta, latnav::core::kPi / 4, 1e-12);
}

TEST(Trajectory, ErrorsNameTheSourceLineAndColumn) {
  const auto message = [](const std::string& text) {
    auto t = parseTrajectoryCsv(text, "d.csv");
    EXPECT_FALSE(t);
    return t ? std::string() : t.error().message;
  };
  EXPECT_EQ(message(""), "d.csv: empty trajectory file (expected a header such as 't,x,y,theta')");
  EXPECT_EQ(message("t,x,theta\n0,1,0\n"), "d.csv:1: header must name columns 'x' and 'y', got 't,x,theta'");
  EXPECT_EQ(message("x,y\n"), "d.csv: trajectory has a header but no poses");
  EXPECT_EQ(message("x,y,theta\n1,2,0\n1,2\n"), "d.csv:3: expected 3 columns, got 2");
  EXPECT_EQ(message("x,y\n1,2\n1,abc\n"), "d.csv:3: column 'y': expected a finite number, got 'abc'");
  EXPECT_EQ(message("# c\nx,y\nnan,2\n"), "d.csv:3: column 'x': expected a finite number, got 'nan'");
  EXPECT_EQ(message("t,x,y\ninf,1,2\n"), "d.csv:2: column 't': expected a finite number, got 'inf'");
}
