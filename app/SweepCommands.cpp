#include "SweepCommands.hpp"

#include "CliSupport.hpp"

#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <nlohmann/json.hpp>

#include <chrono>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <sstream>
#include <thread>

#include "latnav/core/AtomicFile.hpp"
#include "latnav/experiments/Sweep.hpp"

extern char** environ;

namespace latnav::app {

namespace fs = std::filesystem;
using json = nlohmann::json;

struct SweepCommands {
  CLI::App* sweep = nullptr;
  CLI::App* cell = nullptr;
  CLI::App* collect = nullptr;
  std::string spec, out = "out/sweep", backend = "local", root, dir;
  int jobs = 0;
  bool wait = false, dryRun = false;
  std::size_t index = 0;
};

std::shared_ptr<SweepCommands> addSweepCommands(CLI::App& experiment) {
  auto c = std::make_shared<SweepCommands>();
  c->sweep = experiment.add_subcommand(
      "sweep", "run an experiment sweep (seeds x behaviours x parameter axes) here or as a Slurm job array");
  c->sweep->add_option("spec", c->spec, "sweep spec YAML (docs/sweeps.md)")->required();
  c->sweep->add_option("--out", c->out, "sweep folder (sweep.json, cells/, logs/, report.md)")->capture_default_str();
  c->sweep->add_option("--backend", c->backend, "local: worker processes here; slurm: sbatch --array, one task per cell")
      ->check(CLI::IsMember({"local", "slurm"}))
      ->capture_default_str();
  c->sweep->add_option("--jobs", c->jobs, "local: cells at once (default: the CPU count / slurm.cpus_per_task)")
      ->check(CLI::Range(1, 4096));
  c->sweep->add_flag("--wait", c->wait, "slurm: wait for the array to finish, then collect");
  c->sweep->add_flag("--dry-run", c->dryRun, "write sweep.json (and the batch script) and list the cells; run nothing");
  c->sweep->add_option("--root", c->root, "latnav's folder with profiles/, features/ and sim/ (default: found from the binary)");
  c->cell = experiment.add_subcommand("cell", "run one cell of a sweep (what each array task runs)");
  c->cell->add_option("dir", c->dir, "sweep folder")->required();
  c->cell->add_option("--index", c->index, "the cell's index in sweep.json")->required()->check(app::kWholeNumber);
  c->collect = experiment.add_subcommand("collect", "merge a sweep's finished cells: report.md, results.json, statistics");
  c->collect->add_option("dir", c->dir, "sweep folder")->required();
  return c;
}

namespace {

std::string selfExe() {
  std::error_code ec;
  const auto p = fs::read_symlink("/proc/self/exe", ec);
  return ec ? std::string("latnav") : p.string();
}

struct Captured {
  int status = -1;  //!< exit code; -1: could not start
  std::string out, err;
};

//! Runs argv[0] (found on PATH) with its output captured.
Captured capture(const std::vector<std::string>& args) {
  Captured r;
  int outPipe[2], errPipe[2];
  if (pipe(outPipe) != 0) return r;
  if (pipe(errPipe) != 0) {
    close(outPipe[0]), close(outPipe[1]);
    return r;
  }
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_adddup2(&fa, outPipe[1], 1);
  posix_spawn_file_actions_adddup2(&fa, errPipe[1], 2);
  posix_spawn_file_actions_addclose(&fa, outPipe[0]);
  posix_spawn_file_actions_addclose(&fa, errPipe[0]);
  std::vector<char*> argv;
  for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  pid_t pid = 0;
  const int rc = posix_spawnp(&pid, argv[0], &fa, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&fa);
  close(outPipe[1]), close(errPipe[1]);
  if (rc != 0) {
    close(outPipe[0]), close(errPipe[0]);
    r.err = std::strerror(rc);
    return r;
  }
  // Two pipes read in turn: the outputs here are small (job ids, squeue lines).
  char buf[4096];
  for (int fd : {outPipe[0], errPipe[0]}) {
    std::string& to = fd == outPipe[0] ? r.out : r.err;
    ssize_t n;
    while ((n = read(fd, buf, sizeof buf)) > 0) to.append(buf, static_cast<std::size_t>(n));
    close(fd);
  }
  int status = 0;
  waitpid(pid, &status, 0);
  r.status = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + (WIFSIGNALED(status) ? WTERMSIG(status) : 0);
  return r;
}

std::string trimmed(std::string s) {
  while (!s.empty() && (s.back() == '\n' || s.back() == '\r' || s.back() == ' ')) s.pop_back();
  return s;
}

std::string cellLine(const experiments::SweepCell& c, const std::vector<std::string>& labels) {
  return c.name + " (" + c.behaviour + ", seed " + std::to_string(c.seed) + ", " + labels[c.variant] + ")";
}

int collectAndPrint(const std::string& dir, bool jsonOut, bool quiet) {
  auto merged = experiments::collectSweep(dir);
  if (!merged) return fail(merged.error().message);
  if (jsonOut) {
    printJson(json{{"report", (fs::path(dir) / "report.md").string()}, {"finished", merged->finished},
                      {"failed", merged->failed}, {"pending", merged->pending}, {"stale", merged->stale}}, -1);
  } else {
    if (!quiet) std::cout << merged->markdown;
    std::cout << "collected " << merged->finished << " finished cells (" << merged->failed << " failed, "
              << merged->pending << " pending" << (merged->stale ? ", " + std::to_string(merged->stale) + " stale" : "")
              << "): wrote " << (fs::path(dir) / "report.md").string() << ", results.json, gap_intervals.png\n";
  }
  return merged->failed > 0 ? fail(std::to_string(merged->failed) + " cells failed (first: " + merged->failures.front() +
                                   "); rerun the sweep to retry them")
                            : kExitOk;
}

//! At most `jobs` cells at once as child processes of this binary, each writing logs/cell-N.log.
int runLocal(const std::string& dir, const experiments::SweepPlan& plan, const std::vector<std::size_t>& todo, int jobs) {
  const std::string exe = selfExe();
  std::map<pid_t, std::size_t> running;
  std::size_t next = 0, done = 0, failed = 0;
  const auto t0 = std::chrono::steady_clock::now();
  auto start = [&](std::size_t index) -> bool {
    const auto& c = plan.cells[index];
    const std::string log = (fs::path(dir) / "logs" / ("cell-" + std::to_string(index) + ".log")).string();
    posix_spawn_file_actions_t fa;
    posix_spawn_file_actions_init(&fa);
    posix_spawn_file_actions_addopen(&fa, 1, log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    posix_spawn_file_actions_adddup2(&fa, 1, 2);
    const std::string idx = std::to_string(index);
    std::vector<std::string> args = {exe, "experiment", "cell", dir, "--index", idx};
    std::vector<char*> argv;
    for (auto& a : args) argv.push_back(a.data());
    argv.push_back(nullptr);
    pid_t pid = 0;
    const int rc = posix_spawn(&pid, exe.c_str(), &fa, nullptr, argv.data(), environ);
    posix_spawn_file_actions_destroy(&fa);
    if (rc != 0) {
      std::cerr << "sweep: cannot start " << exe << " for " << c.name << ": " << std::strerror(rc) << "\n";
      return false;
    }
    running[pid] = index;
    std::cerr << "sweep: started " << cellLine(c, plan.variantLabels) << ", log " << log << "\n";
    return true;
  };
  while (next < todo.size() || !running.empty()) {
    while (next < todo.size() && static_cast<int>(running.size()) < jobs)
      if (!start(todo[next++])) ++failed, ++done;
    if (running.empty()) break;
    int status = 0;
    const pid_t pid = waitpid(-1, &status, 0);
    if (pid < 0) break;
    const auto it = running.find(pid);
    if (it == running.end()) continue;
    const std::size_t index = it->second;
    running.erase(it);
    ++done;
    const bool ok = WIFEXITED(status) && WEXITSTATUS(status) == 0;
    if (!ok) ++failed;
    const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    std::cerr << "sweep: " << (ok ? "finished " : "FAILED ") << cellLine(plan.cells[index], plan.variantLabels) << " ("
              << done << " of " << todo.size() << ", " << static_cast<long>(s) << " s)"
              << (ok ? "" : "; see logs/cell-" + std::to_string(index) + ".log") << "\n";
  }
  return static_cast<int>(failed);
}

//! The batch script: one array task per cell still to run.
std::string batchScript(const std::string& dir, const experiments::SweepPlan& plan, const std::vector<std::size_t>& todo,
                        const std::string& exe) {
  // Runs of consecutive cells as ranges: "0-11", "2,5-9".
  std::string array;
  for (std::size_t k = 0; k < todo.size();) {
    std::size_t e = k;
    while (e + 1 < todo.size() && todo[e + 1] == todo[e] + 1) ++e;
    array += (array.empty() ? "" : ",") + std::to_string(todo[k]) + (e > k ? "-" + std::to_string(todo[e]) : "");
    k = e + 1;
  }
  if (plan.slurm.maxParallel > 0) array += "%" + std::to_string(plan.slurm.maxParallel);
  const auto& s = plan.slurm;
  std::ostringstream sh;
  sh << "#!/bin/bash\n";
  sh << "# latnav experiment sweep: one array task per cell (" << dir << "/sweep.json); each runs\n";
  sh << "# `latnav experiment cell DIR --index N` and writes DIR/cells/NAME/result.json last, atomically.\n";
  sh << "#SBATCH --job-name=latnav-sweep\n";
  sh << "#SBATCH --array=" << array << "\n";
  sh << "#SBATCH --output=" << dir << "/logs/cell-%a.log\n";
  sh << "#SBATCH --cpus-per-task=" << s.cpusPerTask << "\n";
  if (!s.mem.empty()) sh << "#SBATCH --mem=" << s.mem << "\n";
  if (!s.time.empty()) sh << "#SBATCH --time=" << s.time << "\n";
  if (!s.partition.empty()) sh << "#SBATCH --partition=" << s.partition << "\n";
  if (!s.account.empty()) sh << "#SBATCH --account=" << s.account << "\n";
  for (const auto& e : s.extra) sh << "#SBATCH " << e << "\n";
  sh << "set -euo pipefail\n";
  sh << "exec \"" << exe << "\" experiment cell \"" << dir << "\" --index \"$SLURM_ARRAY_TASK_ID\"\n";
  return sh.str();
}

//! The last job this sweep submitted, when Slurm still lists it.
std::optional<std::string> activeJob(const std::string& dir) {
  std::ifstream in(fs::path(dir) / "slurm" / "jobs.txt");
  std::string line, last;
  while (std::getline(in, line))
    if (!trimmed(line).empty()) last = trimmed(line);
  if (last.empty()) return std::nullopt;
  const auto q = capture({"squeue", "-h", "-j", last, "-o", "%i"});
  if (q.status == 0 && !trimmed(q.out).empty()) return last;
  return std::nullopt;
}

int runSlurm(const SweepCommands& c, const std::string& dir, const experiments::SweepPlan& plan,
             const std::vector<std::size_t>& todo, bool jsonOut) {
  const std::string exe = plan.slurm.latnav.empty() ? selfExe() : plan.slurm.latnav;
  const std::string script = (fs::path(dir) / "slurm" / "sweep.sbatch").string();
  if (auto s = core::writeFileAtomic(script, batchScript(dir, plan, todo, exe)); !s) return fail(s.error().message);
  if (c.dryRun) {
    std::cout << "wrote " << script << " (" << todo.size() << " array tasks); submit with: sbatch " << script << "\n";
    return kExitOk;
  }
  if (auto job = activeJob(dir))
    return fail("sweep " + dir + ": its Slurm job " + *job +
                " is still queued or running; wait for it (squeue -j " + *job + ") or cancel it (scancel " + *job +
                ") before submitting again");
  const auto submitted = capture({"sbatch", "--parsable", script});
  if (submitted.status < 0)
    return fail("--backend slurm: cannot run sbatch (" + submitted.err +
                "); expected Slurm's client on PATH (Debian: slurm-client or slurm-wlm) and a cluster to submit to");
  if (submitted.status != 0)
    return fail("--backend slurm: sbatch " + script + " failed (exit " + std::to_string(submitted.status) +
                "): " + trimmed(submitted.err));
  std::string job = trimmed(submitted.out);
  if (const auto semi = job.find(';'); semi != std::string::npos) job = job.substr(0, semi);  // "id;cluster"
  {
    std::ofstream jobs(fs::path(dir) / "slurm" / "jobs.txt", std::ios::app);
    jobs << job << "\n";
  }
  std::cerr << "sweep: submitted Slurm job " << job << " (" << todo.size() << " array tasks, script " << script << ")\n";
  if (!c.wait) {
    std::cout << "submitted job " << job << "; when it has finished: latnav experiment collect " << dir << "\n";
    return kExitOk;
  }
  const auto t0 = std::chrono::steady_clock::now();
  std::size_t lastFinished = static_cast<std::size_t>(-1);
  for (;;) {
    const auto q = capture({"squeue", "-h", "-j", job, "-o", "%i"});
    // squeue forgets a finished job after MinJobAge; "Invalid job id" then means done.
    const bool listed = q.status == 0 && !trimmed(q.out).empty();
    // Progress only: result files present (collect checks each one's options afterwards).
    std::size_t finished = 0;
    for (const auto& cell : plan.cells) {
      std::error_code ec;
      finished += fs::exists(fs::path(dir) / "cells" / cell.name / "result.json", ec) ? 1 : 0;
    }
    if (finished != lastFinished) {
      const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      std::cerr << "sweep: job " << job << ": " << finished << " of " << plan.cells.size() << " cells finished ("
                << static_cast<long>(s) << " s)\n";
      lastFinished = finished;
    }
    if (!listed) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(500));
  }
  return collectAndPrint(dir, jsonOut, false);
}

int runSweep(const SweepCommands& c, bool jsonOut) {
  auto spec = experiments::loadSweepSpec(c.spec, findRoot(c.root));
  if (!spec) return fail(spec.error().message);
  const std::string dir = fs::absolute(c.out).lexically_normal().string();
  auto plan = experiments::writeSweepPlan(*spec, dir);
  if (!plan) return fail(plan.error().message);
  const auto states = experiments::sweepCellStates(dir, *plan);
  std::vector<std::size_t> todo;
  std::size_t finished = 0;
  for (std::size_t i = 0; i < states.size(); ++i)
    if (states[i] == experiments::CellState::Finished) ++finished;
    else todo.push_back(i);
  std::cerr << "sweep: " << plan->cells.size() << " cells (" << spec->variants.size() << " variants x "
            << spec->behaviours.size() << " behaviours x " << spec->seeds.size() << " seeds); " << finished
            << " finished already, " << todo.size() << " to run\n";
  if (c.dryRun && c.backend == "local") {
    for (std::size_t i : todo) std::cout << i << " " << cellLine(plan->cells[i], plan->variantLabels) << "\n";
    std::cout << "wrote " << (fs::path(dir) / "sweep.json").string() << "\n";
    return kExitOk;
  }
  if (todo.empty()) return collectAndPrint(dir, jsonOut, false);
  if (c.backend == "slurm") return runSlurm(c, dir, *plan, todo, jsonOut);
  const int cpus = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  const int jobs = c.jobs > 0 ? c.jobs : std::max(1, cpus / std::max(1, plan->slurm.cpusPerTask));
  runLocal(dir, *plan, todo, jobs);
  return collectAndPrint(dir, jsonOut, false);
}

}  // namespace

int runSweepCommands(const SweepCommands& c, bool jsonOut) {
  if (*c.sweep) return runSweep(c, jsonOut);
  if (*c.collect) return collectAndPrint(c.dir, jsonOut, false);
  if (*c.cell) {
    auto run = experiments::runSweepCell(c.dir, c.index, [](const std::string& s) { std::cerr << "cell " << s << "\n"; });
    if (!run) return fail(run.error().message);
    if (jsonOut)
      printJson(json{{"cell", c.index}, {"seconds", run->seconds}}, -1);
    else
      std::cout << "cell " << c.index << " finished in " << static_cast<long>(run->seconds) << " s\n";
    return kExitOk;
  }
  return -1;
}

}  // namespace latnav::app
