#include "latnav/core/Progress.hpp"

#include <gtest/gtest.h>

#include <sstream>
#include <stdexcept>
#include <thread>

namespace latnav::core {
namespace {

TEST(Progress, TextsSayTheShareDoneAndTheTimeLeft) {
  EXPECT_EQ(Progress::formatDuration(44.6), "45 s");
  EXPECT_EQ(Progress::formatDuration(200.0), "3 min 20 s");
  EXPECT_EQ(Progress::formatDuration(3900.0), "1 h 05 min");
  EXPECT_EQ(Progress::barText(0, 12, 5.0), "[------------------------] 0/12 0 %");
  // 3 of 12 in 30 s: 10 s a step, 9 steps left.
  EXPECT_EQ(Progress::barText(3, 12, 30.0), "[######------------------] 3/12 25 %, about 1 min 30 s left");
  EXPECT_EQ(Progress::barText(12, 12, 61.0), "[########################] 12/12 100 %, done in 1 min 1 s");
  EXPECT_EQ(Progress::barText(4, 0, 3.0), "[------------------------] 4/?");
  EXPECT_EQ(Progress::countText(3, 12, 30.0), "3/12 25 %, about 1 min 30 s left");
}

TEST(Progress, OffATerminalMessagesAndCountsArePlainLines) {
  std::ostringstream out;
  double now = 100.0;
  {
    Progress p(out, "bench", false, [&] { return now; });
    p.message("bench: sbpl-env1, arastar, run 1 of 1");
    now += 10.0;
    p.count(1, 4);
    p.count(1, 4);  // unchanged: no second line
    now += 10.0;
    p.count(2, 4);
  }
  EXPECT_EQ(out.str(),
            "bench: sbpl-env1, arastar, run 1 of 1\n"
            "bench: 1/4 25 %, about 30 s left\n"
            "bench: 2/4 50 %, about 20 s left\n");
  EXPECT_EQ(out.str().find('\r'), std::string::npos);
  EXPECT_EQ(out.str().find('\033'), std::string::npos);
}

TEST(Progress, OnATerminalTheBarAppearsAfterTwoSecondsBelowTheMessagesAndIsClearedAtTheEnd) {
  std::ostringstream out;
  double now = 0.0;
  Progress p(out, "experiment", true, [&] { return now; });
  p.message("first");
  p.count(1, 10);
  EXPECT_EQ(out.str(), "first\n");  // within the first 2 s: no bar
  now = 4.0;
  p.count(2, 10);
  EXPECT_EQ(out.str(), "first\n\r\033[Kexperiment [####--------------------] 2/10 20 %, about 16 s left");
  now = 4.05;
  p.count(3, 10);  // within the redraw interval: not drawn
  EXPECT_EQ(out.str().find("3/10"), std::string::npos);
  now = 5.0;
  p.message("second");  // the bar cleared, the line, the bar again below it
  const std::string s = out.str();
  EXPECT_NE(s.find("16 s left\r\033[Ksecond\n\r\033[Kexperiment [#######-----------------] 3/10 30 %"),
            std::string::npos)
      << s;
  p.finish();
  EXPECT_EQ(out.str().substr(out.str().size() - 4), "\r\033[K");
  const std::size_t size = out.str().size();
  p.count(4, 10);
  p.finish();
  EXPECT_EQ(out.str().size(), size);  // nothing after finish
}

// One long call with a time budget: on a terminal a bar of the seconds taken against the budget
// while it runs (the Progress clock here says "long past the 2 s" at once), cleared at the end;
// the call's result or exception passed on; off a terminal nothing printed.
TEST(Progress, RunTimedShowsTheSecondsOfALongCallAgainstItsBudget) {
  std::ostringstream out;
  int clockCalls = 0;
  const auto clock = [&] { return clockCalls++ == 0 ? 0.0 : 100.0; };
  const int r = runTimed(
      [] {
        std::this_thread::sleep_for(std::chrono::milliseconds(1000));
        return 42;
      },
      out, "plan (s)", true, 5.0, clock);
  EXPECT_EQ(r, 42);
  const std::string s = out.str();
  EXPECT_EQ(s.rfind("\r\033[Kplan (s) [", 0), 0u) << s;
  EXPECT_NE(s.find("/5 "), std::string::npos) << s;
  EXPECT_EQ(s.substr(s.size() - 4), "\r\033[K") << s;  // cleared

  std::ostringstream quiet;
  EXPECT_EQ(runTimed([] { return 7; }, quiet, "plan (s)", false, 5.0), 7);
  EXPECT_TRUE(quiet.str().empty());
  EXPECT_THROW(runTimed([]() -> int { throw std::runtime_error("x"); }, quiet, "plan (s)", true, 0.0),
               std::runtime_error);
}

}  // namespace
}  // namespace latnav::core
