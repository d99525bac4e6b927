// kill -9 (issue 19): `latnav train` and `latnav online` killed with SIGKILL at several points
// while they write learned weights and demonstrations. Every output file present afterwards is
// the old complete version or a complete new one (it loads), never torn, and a temporary file
// left by a killed write is never taken as a result. Timing only decides when to kill; the
// assertions are about the files.
#include <gtest/gtest.h>

#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <nlohmann/json.hpp>
#include <optional>
#include <random>
#include <set>
#include <thread>

#include "../learn/LearnTestSupport.hpp"
#include "latnav/core/AtomicFile.hpp"
#include "latnav/io/LayerStack.hpp"
#include "latnav/learn/Behaviour.hpp"
#include "latnav/learn/DemonstrationStore.hpp"
#include "latnav/learn/MaxEntIoc.hpp"

extern char** environ;

namespace latnav::learn {
namespace {

namespace fs = std::filesystem;

std::string latnavBin() {
  const char* bin = std::getenv("LATNAV_BIN");
  return bin ? bin : LATNAV_BIN_DEFAULT;
}

// A started `latnav ARGS...` with its stdout and stderr in `log`.
pid_t start(const std::vector<std::string>& args, const fs::path& log) {
  std::vector<std::string> all{latnavBin()};
  all.insert(all.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (auto& a : all) argv.push_back(a.data());
  argv.push_back(nullptr);
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, 1, log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_adddup2(&actions, 1, 2);
  pid_t pid = -1;
  const int rc = posix_spawn(&pid, argv[0], &actions, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  return rc == 0 ? pid : -1;
}

enum class Ended { Killed, Exited };

// Waits until `killNow` says so (checked every `poll`), then sends SIGKILL; or the child ends by
// itself first. A safety bound of ten minutes kills it regardless.
Ended killWhen(pid_t pid, const std::function<bool()>& killNow, std::chrono::microseconds poll) {
  const auto bound = std::chrono::steady_clock::now() + std::chrono::minutes(10);
  int status = 0;
  for (;;) {
    if (::waitpid(pid, &status, WNOHANG) == pid) return Ended::Exited;
    if (killNow() || std::chrono::steady_clock::now() > bound) break;
    std::this_thread::sleep_for(poll);
  }
  ::kill(pid, SIGKILL);
  ::waitpid(pid, &status, 0);
  return WIFSIGNALED(status) ? Ended::Killed : Ended::Exited;
}

// True `delay` after its first call (killWhen's first check, just after the start).
std::function<bool()> after(std::chrono::milliseconds delay) {
  return [delay, at = std::optional<std::chrono::steady_clock::time_point>()]() mutable {
    if (!at) at = std::chrono::steady_clock::now() + delay;
    return std::chrono::steady_clock::now() >= *at;
  };
}

std::vector<std::string> filesIn(const fs::path& dir) {
  std::vector<std::string> out;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(dir, ec)) out.push_back(e.path().filename().string());
  std::sort(out.begin(), out.end());
  return out;
}

// writeFileAtomic's temporary name for `target`: ".NAME.tmp.PID" beside it.
bool isTemporaryOf(const std::string& file, const std::string& target) {
  return file.rfind("." + target + ".tmp.", 0) == 0;
}

std::size_t countMatching(const fs::path& dir, const std::function<bool(const std::string&)>& match) {
  std::size_t n = 0;
  for (const auto& f : filesIn(dir)) n += match(f) ? 1 : 0;
  return n;
}

std::string readText(const fs::path& p) { return core::readFile(p.string()).value(); }


// A site (road, grass, obstacle) with demonstrations sampled from known weights.
struct Site {
  fs::path dir, stack, features;
  std::vector<std::string> demos;
};

Site makeSite(const fs::path& dir) {
  Site out;
  out.dir = dir;
  const core::GridGeometry g{60, 50, 0.5, {0.0, 0.0}};
  perception::BinaryMaps maps;
  maps["road"] = testing::blobs(g, 41, 0.4, 3.0);
  maps["grass"] = testing::blobs(g, 42, 0.4, 2.0);
  maps["obstacle"] = core::Grid<std::uint8_t>(g, 0);
  for (int y = 15; y < 35; ++y) maps["obstacle"](30, y) = 1;
  out.stack = dir / "site";
  EXPECT_TRUE(testing::writeBinaryMapsStack(maps, g, out.stack.string()));
  out.features = dir / "set.yaml";
  EXPECT_TRUE(core::writeFileAtomic(out.features.string(),
                                    "name: kill_test\nmaps:\n  - source: road\n    radii: [3, 6]\n  - source: grass\n"
                                    "    radii: [4]\n"));
  const auto set = perception::FeatureSet::load(out.features.string()).value();
  out.demos = testing::writeSampledDemos(set, maps, {-1.2, 0.6, 0.2, 1.0, 0.3, 0.1},
                                         {{{1, 1}, {58, 48}}, {{2, 47}, {57, 3}}, {{1, 25}, {58, 25}},
                                          {{50, 1}, {3, 46}}, {{29, 1}, {29, 48}}, {{58, 40}, {1, 5}}},
                                         dir.string(), 5);
  EXPECT_EQ(out.demos.size(), 6u);
  return out;
}

fs::path freshDir(const std::string& name) {
  // One folder per process: ctest runs the tests of this file in parallel processes.
  const fs::path dir = fs::temp_directory_path() / (name + "_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

// `latnav train --out b.yaml` over an existing b.yaml, killed before it starts writing, while it
// trains, as soon as its temporary file appears and as soon as the result changes: b.yaml is
// always the old behaviour or a complete new one, and only b.yaml is ever loaded as the result.
TEST(KillCli, TrainKilledAnywhereLeavesTheOldOrACompleteNewBehaviour) {
  const fs::path dir = freshDir("latnav_kill_train");
  const Site s = makeSite(dir);
  const fs::path outDir = dir / "out";
  const fs::path out = outDir / "b.yaml";
  std::vector<std::string> args{"train", "--demos"};
  for (const auto& d : s.demos) args.push_back(d);
  args.insert(args.end(), {"--site", s.stack.string(), "--features", s.features.string(), "--out", out.string()});

  // The old version: a short run to completion.
  std::vector<std::string> first = args;
  first.insert(first.end(), {"--init", "zeros", "--max-iterations", "2"});
  const pid_t p0 = start(first, dir / "first.log");
  ASSERT_GT(p0, 0);
  ASSERT_EQ(killWhen(
                p0, [] { return false; }, std::chrono::milliseconds(5)),
            Ended::Exited)
      << readText(dir / "first.log");
  const std::string oldText = readText(out);
  const auto oldBehaviour = Behaviour::load(out.string());
  ASSERT_TRUE(oldBehaviour) << oldBehaviour.error().message;

  std::size_t sawOld = 0, sawNew = 0;
  const std::string name = out.filename().string();
  auto tempAppeared = [&] {
    return countMatching(outDir, [&](const std::string& f) { return isTemporaryOf(f, name); }) > 0;
  };
  std::vector<std::pair<std::string, std::function<bool()>>> points;
  for (int ms : {0, 20, 60, 150, 300, 600})
    points.emplace_back(std::to_string(ms) + " ms", after(std::chrono::milliseconds(ms)));
  points.emplace_back("the temporary file appears", tempAppeared);
  points.emplace_back("b.yaml changes", [&] {
    auto now = core::readFile(out.string());
    return !now || *now != oldText;
  });
  int seed = 2;
  for (auto& [when, killNow] : points) {
    SCOPED_TRACE("killed when " + when);
    // Each run starts over the old version, with weights of its own (another seed).
    ASSERT_TRUE(core::writeFileAtomic(out.string(), oldText));
    std::vector<std::string> run = args;
    run.insert(run.end(), {"--seed", std::to_string(seed++), "--max-iterations", "40"});
    const pid_t pid = start(run, dir / "run.log");
    ASSERT_GT(pid, 0);
    killWhen(pid, killNow, std::chrono::microseconds(200));

    // b.yaml: the old text, or a new behaviour that loads, with its training record.
    ASSERT_TRUE(fs::exists(out));
    const std::string now = readText(out);
    if (now == oldText) {
      ++sawOld;
    } else {
      ++sawNew;
      const auto b = Behaviour::load(out.string());
      ASSERT_TRUE(b) << b.error().message << "\n" << now;
      EXPECT_TRUE(b->training.has_value());
      EXPECT_EQ(b->weights.size(), oldBehaviour->weights.size());
    }
    // Anything else beside it is a killed write's temporary file, which no reader looking for
    // *.yaml results takes (a dot name ending in .tmp.PID); remove it for the next run.
    for (const auto& f : filesIn(outDir)) {
      if (f == name) continue;
      EXPECT_TRUE(isTemporaryOf(f, name)) << "unexpected file " << f;
      EXPECT_NE(fs::path(f).extension(), ".yaml") << f;
      fs::remove(outDir / f);
    }
  }
  EXPECT_EQ(sawOld + sawNew, points.size());
  std::printf("train killed %zu times: %zu left the old behaviour, %zu a complete new one\n", points.size(), sawOld,
              sawNew);
}

// Every demonstration file of the store loads (the store reports no damaged file), every file
// that is not a demonstration is a temporary one the store ignores.
void expectCompleteStore(const fs::path& store, const std::string& when) {
  SCOPED_TRACE(when);
  const auto opened = DemonstrationStore::open(store.string());
  ASSERT_TRUE(opened) << opened.error().message;
  for (const auto& w : opened->warnings()) ADD_FAILURE() << "a damaged demonstration: " << w;
  std::set<std::string> loaded;
  for (const auto& r : opened->records()) {
    loaded.insert(fs::path(r.file).filename().string());
    EXPECT_FALSE(r.trajectory.poses.empty()) << r.file;
  }
  for (const auto& f : filesIn(store)) {
    if (fs::path(f).extension() == ".demo" && f[0] != '.') {
      EXPECT_TRUE(loaded.count(f)) << f << " was not loaded";
      const auto d = DemonstrationStore::decode(readText(store / f), f);
      EXPECT_TRUE(d) << d.error().message;
    } else {
      EXPECT_EQ(f[0], '.') << "unexpected file " << f;
      EXPECT_NE(f.find(".tmp."), std::string::npos) << "unexpected file " << f;
      EXPECT_FALSE(loaded.count(f)) << "a temporary file was loaded: " << f;
    }
  }
}

// `latnav online` killed while it stores demonstrations (and trains on them), then started again
// on the same store (it resumes from what is there) and killed again: the store never holds a torn
// demonstration, and a temporary file is never taken as one (a planted torn one included).
TEST(KillCli, OnlineKilledAnywhereLeavesOnlyCompleteDemonstrations) {
  const fs::path dir = freshDir("latnav_kill_online");
  const fs::path world = dir / "world", events = dir / "events.jsonl", out = dir / "out", store = out / "demos";
  const pid_t w = start({"sim", "world", "--kind", "village", "--size", "130", "--resolution", "0.2", "--seed", "3",
                         "--out", world.string()},
                        dir / "world.log");
  ASSERT_EQ(killWhen(
                w, [] { return false; }, std::chrono::milliseconds(5)),
            Ended::Exited)
      << readText(dir / "world.log");
  const pid_t e = start({"online", "--world", world.string(), "--write-events", events.string()}, dir / "events.log");
  ASSERT_EQ(killWhen(
                e, [] { return false; }, std::chrono::milliseconds(5)),
            Ended::Exited)
      << readText(dir / "events.log");
  ASSERT_TRUE(fs::exists(events)) << readText(dir / "events.log");

  // A torn demonstration a killed writer left behind under its temporary name.
  fs::create_directories(store);
  {
    std::ofstream torn(store / ".000099-demo_9.demo.tmp.4242");
    torn << "latnav-demonstration 1\nname: demo 9\nsite: \ntime: 0\nbytes: 9999\ncrc32: 00000000\n---\nt,x,y,th";
  }
  auto demos = [&] {
    return countMatching(store, [](const std::string& f) { return f[0] != '.' && fs::path(f).extension() == ".demo"; });
  };
  auto temporaries = [&] {
    return countMatching(store,
                         [](const std::string& f) { return f[0] == '.' && f != ".000099-demo_9.demo.tmp.4242"; });
  };
  std::vector<std::pair<std::string, std::function<bool()>>> points;
  points.emplace_back("the first demonstration is stored", [&] { return demos() >= 1; });
  points.emplace_back("300 ms", after(std::chrono::milliseconds(300)));
  points.emplace_back("a temporary demonstration file appears", [&] { return temporaries() > 0; });
  points.emplace_back("two more demonstrations are stored", [&, base = std::size_t{0}]() mutable {
    if (base == 0) base = demos() + 1;  // the count when the run starts (+1: never 0)
    return demos() + 1 >= base + 2;
  });
  points.emplace_back("1.5 s", after(std::chrono::milliseconds(1500)));
  for (auto& [when, killNow] : points) {
    SCOPED_TRACE("killed when " + when);
    const pid_t pid = start({"online", "--world", world.string(), "--events", events.string(), "--out", out.string(),
                             "--iterations", "3", "--budget", "2"},
                            dir / "online.log");
    ASSERT_GT(pid, 0);
    killWhen(pid, killNow, std::chrono::microseconds(200));
    expectCompleteStore(store, "after the kill when " + when);
    if (fs::exists(out / "online.json")) {
      // A report that is there is complete JSON.
      EXPECT_FALSE(nlohmann::json::parse(readText(out / "online.json"), nullptr, false).is_discarded());
    }
  }
  EXPECT_GE(demos(), 1u) << readText(dir / "online.log");
  std::printf("online killed %zu times: the store holds %zu complete demonstrations\n", points.size(), demos());
}

}  // namespace
}  // namespace latnav::learn
