// `latnav plan --planner grid|rrtstar|bitstar|prmstar`: baselines through the tool.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "CliRun.hpp"

namespace {

namespace fs = std::filesystem;
using latnav::testing::CliRun;

//! A 40 x 20 free map at 0.05 m (origin 0, 0) with a wall at columns 20-21 from the bottom up
//! to row 15 (of 20, counted from the bottom).
fs::path writeMap() {
  const fs::path dir = fs::temp_directory_path() / "latnav_baseline_cli_test";
  fs::create_directories(dir);
  {
    std::ofstream pgm(dir / "wall.pgm", std::ios::binary);
    pgm << "P5\n40 20\n255\n";
    for (int row = 0; row < 20; ++row)      // first PGM row = top of the map
      for (int col = 0; col < 40; ++col) {
        const int y = 19 - row;
        const bool wall = (col == 20 || col == 21) && y < 15;
        pgm.put(static_cast<char>(wall ? 0 : 254));
      }
  }
  std::ofstream yaml(dir / "wall.yaml");
  yaml << "image: wall.pgm\nresolution: 0.05\norigin: [0.0, 0.0, 0.0]\nnegate: 0\n"
          "occupied_thresh: 0.65\nfree_thresh: 0.196\n";
  return dir / "wall.yaml";
}

}  // namespace

TEST(BaselineCli, GridPlannerSolvesAndReportsLength) {
  const std::string map = writeMap().string();
  // From cell (5, 2) to (35, 2) around the wall: up to row 15 and down again.
  CliRun r = latnav::testing::runLatnav("plan --planner grid --map " + map +
                                        " --start 0.275,0.125,0 --goal 1.775,0.125,0 --unknown-lethal");
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_NE(r.out.find("planner: grid"), std::string::npos) << r.out;
  // Over the wall's top (row 15): 13 diagonals up, 2 straight in, 2 straight across (no corner
  // cutting at the wall's corners), 13 diagonals down: (4 + 26 sqrt 2) * 0.05 m = 2.038478 m.
  EXPECT_NE(r.out.find("length_m: 2.03848\n"), std::string::npos) << r.out;
  CliRun j = latnav::testing::runLatnav("--json plan --planner grid --map " + map +
                                        " --start 0.275,0.125,0 --goal 0.925,0.125,0");
  ASSERT_EQ(j.code, 0) << j.out;
  EXPECT_NE(j.out.find("\"length_m\": 0.65"), std::string::npos) << j.out;  // 13 cells, straight
}

TEST(BaselineCli, DijkstraFindsTheGridSearchesLength) {
  // The same search without its heuristic: the same optimal path round the wall.
  const std::string map = writeMap().string();
  CliRun r = latnav::testing::runLatnav("plan --planner dijkstra --map " + map +
                                        " --start 0.275,0.125,0 --goal 1.775,0.125,0 --unknown-lethal");
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_NE(r.out.find("planner: dijkstra"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("length_m: 2.03848\n"), std::string::npos) << r.out;
}

TEST(BaselineCli, StatusesAndErrors) {
  const std::string map = writeMap().string();
  CliRun goal = latnav::testing::runLatnav("plan --planner grid --map " + map +
                                           " --start 0.275,0.125,0 --goal 1.025,0.125,0");
  EXPECT_EQ(goal.code, 5) << goal.out;
  CliRun rrt = latnav::testing::runLatnav("plan --planner rrtstar --footprint-box 0.2,0.1 --map " + map +
                                          " --start 0.95,0.3,0 --goal 1.8,0.3,0");
  EXPECT_EQ(rrt.code, 4) << rrt.out;  // the box's front reaches the wall at x = 1.0
  EXPECT_NE(rrt.out.find("the footprint at the start"), std::string::npos) << rrt.out;
  CliRun bad = latnav::testing::runLatnav("plan --planner rrt --map " + map + " --start 0.3,0.3,0 --goal 1.8,0.3,0");
  EXPECT_EQ(bad.code, 2);
  EXPECT_NE(bad.out.find("--planner: unknown planner 'rrt' (expected lattice, grid, dijkstra, rrtstar, bitstar or prmstar)"),
            std::string::npos)
      << bad.out;
  CliRun prm = latnav::testing::runLatnav("plan --planner prmstar --space dubins --map " + map +
                                          " --start 0.3,0.3,0 --goal 1.8,0.3,0");
  EXPECT_EQ(prm.code, 2);
  EXPECT_NE(prm.out.find("prmstar needs the reeds_shepp space"), std::string::npos) << prm.out;
  CliRun nomap = latnav::testing::runLatnav("plan --planner grid --start 0.3,0.3,0 --goal 1.8,0.3,0");
  EXPECT_EQ(nomap.code, 2);
  EXPECT_NE(nomap.out.find("--planner grid plans on --map M.yaml"), std::string::npos) << nomap.out;
}
