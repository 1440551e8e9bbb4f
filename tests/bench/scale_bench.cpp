// mrtmp-bench-scale: how the system scales with the number of agent processes. For each
// R, a whole `mrtmp run` of a generated scene with R Pandas around one square table, or
// (--cells) in R/2 work cells of two Pandas each, objects and targets scaled with R. Prints per R:
// targets picked, those the feasibility oracle finds reachable (`mrtmp run --reach`, before the
// roles start; --no-reach skips it), wall time, allocation rounds, the newest round's time,
// samples delivered per second (all processes), CPU seconds and peak RSS of the world, the
// allocator and the agents (median and largest), from the launcher's wait4 of each process.
// Exits non-zero unless every run picked every reachable target (with --no-reach: every
// target) with zero collisions.
//
// It starts DDS processes: run it in a private network namespace,
//   deploy/run-isolated.sh build/bin/mrtmp-bench-scale [--robots 2,4,8,16,32]
#include <algorithm>
#include <filesystem>
#include <iostream>

#include <fmt/format.h>
#include <CLI/CLI.hpp>

#include "bench_run.h"
#include "bench_stats.h"
#include "mrtmp/common/paths.h"
#include "mrtmp/common/process.h"
#include "mrtmp/common/report.h"

namespace fs = std::filesystem;
using namespace mrtmp;
using json = nlohmann::json;
using bench::MrtmpRun;
using bench::RunMrtmp;

namespace {

struct Options {
  std::vector<int> robots = {2, 4, 8, 16, 32};
  int objects_per_robot = 3;
  int robots_per_target = 2;  // R / this targets (at least 1)
  int seed = 1;
  bool cells = false;  // R/2 two-robot work cells, one target each, instead of one table
  std::string out_dir = "/tmp/mrtmp-bench-scale";
  std::string json;
  double timeout = 1800;
  bool reach = true;  // ask the feasibility oracle first (mrtmp run --reach)
  std::string mrtmp;  // default: beside this executable
};

class ScaleBench : public Role {
 public:
  explicit ScaleBench(Options o) : o_(std::move(o)) {}

  int Run(StopSignal& stop) override {
    if (o_.mrtmp.empty()) o_.mrtmp = (ExecutableDir() / "mrtmp").string();
    fs::create_directories(o_.out_dir);
    std::vector<json> rows;
    int failed = 0;
    std::cout << fmt::format(
        "{:>3} {:>4} {:>7} {:>5} {:>7} {:>6} {:>8} {:>9} {:>8} {:>8} {:>8} {:>8} {:>8} {:>8}  {}\n",
        "R", "objs", "picked", "reach", "wall s", "rounds", "round s", "samples/s", "world s",
        "world MB", "alloc s", "alloc MB", "agent s", "agent MB", "verdict");
    for (int r : o_.robots) {
      if (stop.stop_requested()) return 128 + stop.signal_number();
      const int objects = o_.objects_per_robot * r;
      const int targets = std::max(1, r / o_.robots_per_target);
      const std::string dir = fmt::format("{}/r{}", o_.out_dir, r);
      if (o_.cells && r % 2 != 0) {
        std::cout << fmt::format("R={}: work cells have two robots each; skipped\n", r);
        ++failed;
        continue;
      }
      const std::string scene =
          o_.cells ? fmt::format("--cells {} --objects {} --num-targets 1", r / 2,
                                 2 * o_.objects_per_robot)
                   : fmt::format("--robots {} --objects {} --num-targets {}", r, objects, targets);
      // Many agents start slowly on two cores: give them time to be ready.
      const MrtmpRun run = RunMrtmp(o_.mrtmp,
                                    fmt::format("{} --seed {} --agent-wait 300 --progress off{}",
                                                scene, o_.seed, o_.reach ? " --reach" : ""),
                                    dir, o_.timeout);
      if (!run.no_report.empty()) {
        std::cout << fmt::format("R={}: no report ({}); see {}.log\n", r, run.no_report, dir);
        ++failed;
        continue;
      }
      const json& rep = run.report;
      // Every target the oracle finds reachable picked (without the oracle: every target),
      // nothing collided.
      int reachable = 0, reachable_picked = 0;
      const json reach = rep.value("reach", json::object());
      for (const auto& [t, v] : reach.items()) {
        if (!v.value("feasible", false)) continue;
        ++reachable;
        reachable_picked += rep["targets"].value(t, json::object()).value("status", "") == "picked";
      }
      const bool ok =
          o_.reach ? rep.value("collisions", 1) == 0 && reachable_picked == reachable : run.ok();
      if (!ok) ++failed;
      json row = {{"robots", r},
                  {"objects", objects},
                  {"targets_total", rep.value("targets_total", 0)},
                  {"targets_picked", rep.value("targets_picked", 0)},
                  {"collisions", rep.value("collisions", 0)},
                  {"wall_s", rep.value("wall_s", 0.0)},
                  {"ok", ok}};
      if (o_.reach) {
        row["targets_reachable"] = reachable;
        row["reachable_picked"] = reachable_picked;
      }
      double samples = 0;
      std::vector<double> agent_cpu, agent_rss;
      for (const auto& p : rep["processes"]) {
        const json& pr = p.value("report", json::object());
        if (pr.contains("received") && pr["received"].contains("samples")) {
          for (const auto& [topic, c] : pr["received"]["samples"].items()) {
            samples += c.value("accepted", 0) + c.value("rejected", 0);
          }
        }
        const std::string role = p.value("role", "");
        const double cpu = p.value("cpu_s", 0.0), rss = p.value("max_rss_mb", 0.0);
        if (role == "agent") {
          agent_cpu.push_back(cpu);
          agent_rss.push_back(rss);
        } else {
          row[role + "_cpu_s"] = cpu;
          row[role + "_max_rss_mb"] = rss;
        }
        if (role == "allocator" && pr.contains("round_seconds")) {
          row["round_s"] = pr["round_seconds"].value("total", 0.0);
          row["rounds"] = pr["round_seconds"].value("round", 0);
        }
      }
      row["samples_per_s"] =
          row["wall_s"].get<double>() > 0 ? samples / row["wall_s"].get<double>() : 0;
      row["agent_cpu_s_median"] = bench::Quantile(agent_cpu, 0.5);
      row["agent_cpu_s_max"] =
          agent_cpu.empty() ? 0 : *std::max_element(agent_cpu.begin(), agent_cpu.end());
      row["agent_rss_mb_median"] = bench::Quantile(agent_rss, 0.5);
      row["agent_rss_mb_max"] =
          agent_rss.empty() ? 0 : *std::max_element(agent_rss.begin(), agent_rss.end());
      std::cout << fmt::format(
          "{:>3} {:>4} {:>3}/{:<3} {:>5} {:>7.1f} {:>6} {:>8.3f} {:>9.0f} {:>8.1f} {:>8.0f} "
          "{:>8.1f} "
          "{:>8.0f} {:>3.1f}/{:<4.1f} {:>3.0f}/{:<4.0f}  {}\n",
          r, objects, row["targets_picked"].get<int>(), row["targets_total"].get<int>(),
          o_.reach ? std::to_string(reachable) : std::string("-"), row["wall_s"].get<double>(),
          row.value("rounds", 0), row.value("round_s", 0.0), row["samples_per_s"].get<double>(),
          row.value("world_cpu_s", 0.0), row.value("world_max_rss_mb", 0.0),
          row.value("allocator_cpu_s", 0.0), row.value("allocator_max_rss_mb", 0.0),
          row["agent_cpu_s_median"].get<double>(), row["agent_cpu_s_max"].get<double>(),
          row["agent_rss_mb_median"].get<double>(), row["agent_rss_mb_max"].get<double>(),
          ok ? "ok" : "FAILED: " + rep.value("summary", std::string()).substr(0, 120));
      std::cout.flush();
      rows.push_back(row);
    }
    std::cout << "reach: targets the feasibility oracle finds reachable; rounds: allocation "
                 "rounds; round s: the newest round (announce to accepted); agent s and agent "
                 "MB: median/largest over the agents; samples/s: samples delivered to every "
                 "reader of every process, per wall second\n";
    if (!o_.json.empty()) WriteFileAtomically(o_.json, json(rows).dump(2) + "\n");
    return failed == 0 ? kExitOk : kExitFailure;
  }

 private:
  Options o_;
};

}  // namespace

int main(int argc, char** argv) {
  Options o;
  return RunProcess(
      argc, argv,
      {"mrtmp-bench-scale", "bench", "scaling with the number of agent processes (mrtmp run)"},
      [&](CLI::App& app, CommonOptions&) {
        app.add_option("--robots", o.robots, "robot counts R")
            ->delimiter(',')
            ->check(CLI::Range(1, 100))
            ->capture_default_str();
        app.add_option("--objects-per-robot", o.objects_per_robot, "objects per robot")
            ->check(CLI::Range(1, 16))
            ->capture_default_str();
        app.add_option("--robots-per-target", o.robots_per_target,
                       "targets: R divided by this (at least 1)")
            ->check(CLI::Range(1, 100))
            ->capture_default_str();
        app.add_option("--seed", o.seed, "generator seed")->capture_default_str();
        app.add_flag("--cells", o.cells,
                     "R/2 work cells of two robots and one target each (--robots-per-target "
                     "is ignored), instead of one table");
        app.add_option("--out", o.out_dir, "directory for the runs' reports and logs")
            ->capture_default_str();
        app.add_option("--timeout", o.timeout, "seconds one run may take")->capture_default_str();
        app.add_flag("!--no-reach", o.reach,
                     "skip the feasibility oracle: every target must be picked");
        app.add_option("--mrtmp", o.mrtmp, "the mrtmp launcher (default: beside this one)");
        app.add_option("--json", o.json, "also write every run's row here");
      },
      [&](const CommonOptions&) { return std::make_unique<ScaleBench>(o); });
}
