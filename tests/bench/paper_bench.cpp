// mrtmp-bench-paper: the paper's experiment (sec. 4) reproduced: two Pandas, 6 to 64
// objects, 3 seeds each (random targets), every run a full `mrtmp run` (world, allocator,
// agents as processes over DDS). Prints our Table 2 (per robot: network depth d, total task
// planning and motion planning time, motion-planning attempts, objects re-arranged)
// beside the paper's numbers with the ratio, and our Table 1 (per-module averages) beside
// the paper's. Exits non-zero unless every run picked every target with zero collisions.
//
// It starts DDS processes: run it in a private network namespace,
//   deploy/run-isolated.sh build/bin/mrtmp-bench-paper [--sizes 6,20] [--seeds 1,2,3]
#include <filesystem>
#include <iostream>
#include <map>

#include <fmt/format.h>
#include <CLI/CLI.hpp>

#include "bench_run.h"
#include "mrtmp/common/paths.h"
#include "mrtmp/common/process.h"
#include "mrtmp/common/report.h"

namespace fs = std::filesystem;
using namespace mrtmp;
using json = nlohmann::json;
using bench::MrtmpRun;
using bench::RunMrtmp;

namespace {

// The paper's Table 2 (its "Statistics for robots r1 and r2"): facts copied from it.
struct PaperRow {
  int objects;
  double d;
  double tp[2], mp[2], attempts[2], rearranged[2];
};
const std::vector<PaperRow> kPaperTable2 = {
    {6, 2.33, {1.5505, 1.1201}, {16.339, 13.207}, {36.66, 31.33}, {1.66, 1.0}},
    {8, 2.66, {1.422, 1.1478}, {13.721, 18.154}, {32.66, 28.66}, {1.66, 1.0}},
    {9, 2.33, {1.3532, 2.415}, {16.909, 18.520}, {30.66, 40.0}, {1.0, 2.33}},
    {12, 4, {2.4025, 2.0532}, {20.3363, 17.825}, {42.66, 37.66}, {2.66, 2.33}},
    {16, 4.66, {2.755, 2.6326}, {20.1718, 22.830}, {47.66, 45.66}, {3.33, 3.33}},
    {20, 3.66, {2.125, 4.022}, {17.618, 25.182}, {42.33, 61.33}, {2.66, 5.33}},
    {30, 5.75, {3.464, 4.748}, {25.854, 45.226}, {56.75, 83.75}, {4.25, 5.75}},
    {49, 17, {8.642, 6.886}, {81.361, 49.593}, {147.0, 106.66}, {6.33, 10.66}},
    {64, 22.6, {9.053, 5.271}, {132.179, 66.994}, {203.0, 109.875}, {12.2, 7.0}},
};
// The paper's Table 1 ("Average computation times for different modules"), averages.
const std::vector<std::pair<std::string, double>> kPaperTable1 = {
    {"AND/OR graphs [s per graph]", 0.03213},   {"network search [s per graph]", 0.8992},
    {"motion planner (attempts)", 18.320},      {"motion execution (attempts)", 6.3126},
    {"motion planner [s per attempt]", 0.8010}, {"motion execution [s per attempt]", 4.7490},
};

struct Options {
  std::vector<int> sizes = {6, 8, 9, 12, 16, 20, 30, 49, 64};
  std::vector<int> seeds = {1, 2, 3};
  std::string out_dir = "/tmp/mrtmp-bench-paper";
  std::string json;
  double timeout = 600;
  std::string mrtmp;  // default: beside this executable
  std::string extra;  // more arguments for every mrtmp run
};

struct RobotRun {
  double d = 0, tp = 0, mp = 0, attempts = 0, rearranged = 0;
  double graph_s = 0, search_s = 0, executions = 0, exec_sim_s = 0;
};

double Mean(const std::vector<double>& v) {
  double s = 0;
  for (double x : v) s += x;
  return v.empty() ? 0 : s / static_cast<double>(v.size());
}

class PaperBench : public Role {
 public:
  explicit PaperBench(Options o) : o_(std::move(o)) {}

  int Run(StopSignal& stop) override {
    if (o_.mrtmp.empty()) o_.mrtmp = (ExecutableDir() / "mrtmp").string();
    fs::create_directories(o_.out_dir);
    // per size: per robot index: runs
    std::map<int, std::vector<RobotRun>> per_robot[2];
    std::vector<json> runs;
    int failed = 0;
    for (int n : o_.sizes) {
      for (int seed : o_.seeds) {
        if (stop.stop_requested()) return 128 + stop.signal_number();
        const std::string tag = fmt::format("{}-objects-seed-{}", n, seed);
        const std::string dir = o_.out_dir + "/" + tag;
        const MrtmpRun run =
            RunMrtmp(o_.mrtmp, fmt::format("--objects {} --seed {} {}", n, seed, o_.extra), dir,
                     o_.timeout);
        if (!run.no_report.empty()) {
          std::cout << fmt::format("{}: no report ({}); see {}.log\n", tag, run.no_report, dir);
          ++failed;
          continue;
        }
        const json& r = run.report;
        const bool ok = run.ok();
        if (!ok) ++failed;
        std::cout << fmt::format("{:<24} {:<7} picked {}/{} collisions {} wall {:6.1f} s  {}\n",
                                 tag, ok ? "ok" : "FAILED", r.value("targets_picked", 0),
                                 r.value("targets_total", 0), r.value("collisions", 0),
                                 r.value("wall_s", 0.0),
                                 ok ? "" : r.value("summary", std::string()).substr(0, 160));
        std::cout.flush();
        json entry = {{"objects", n},
                      {"seed", seed},
                      {"ok", ok},
                      {"summary", r["summary"]},
                      {"wall_s", r["wall_s"]},
                      {"makespan_s", r["makespan_s"]}};
        int k = 0;
        for (const auto& rb : r["robots"]) {
          if (k > 1 || !rb.contains("network_depth")) break;
          RobotRun x;
          x.d = rb["network_depth"];
          x.tp = rb["task_planning_s"];
          x.mp = rb["motion_planning_s"];
          x.attempts = rb["motion_planning_attempts"];
          x.rearranged = rb["objects_rearranged"];
          x.graph_s = rb["and_or_graph_s"];
          x.search_s = rb["network_search_s"];
          x.executions = rb["execution_attempts"];
          x.exec_sim_s = rb["execution_sim_s"];
          per_robot[k][n].push_back(x);
          entry["robots"].push_back(rb);
          ++k;
        }
        runs.push_back(entry);
      }
    }
    PrintTable2(per_robot);
    PrintTable1(per_robot);
    const std::size_t total = o_.sizes.size() * o_.seeds.size();
    std::cout << fmt::format("{} of {} runs picked every target with zero collisions\n",
                             total - static_cast<std::size_t>(failed), total);
    if (!o_.json.empty()) WriteReport(o_.json, {{"runs", runs}});
    return failed == 0 ? kExitOk : kExitFailure;
  }

 private:
  void PrintTable2(const std::map<int, std::vector<RobotRun>> (&per_robot)[2]) const {
    std::cout << fmt::format(
        "\nTable 2, means over the seeds: ours / paper (ratio). d is the robot's network "
        "depth (the paper gives one d per row); TP, MP in s.\n");
    for (int k = 0; k < 2; ++k) {
      std::cout << fmt::format("robot r{}\n{:>7} {:>22} {:>24} {:>24} {:>24} {:>22}\n", k + 1,
                               "objects", "d", "TP [s]", "MP [s]", "MP attempts", "re-arranged");
      for (const auto& p : kPaperTable2) {
        auto it = per_robot[k].find(p.objects);
        if (it == per_robot[k].end()) continue;
        std::vector<double> d, tp, mp, at, re;
        for (const auto& x : it->second) {
          d.push_back(x.d);
          tp.push_back(x.tp);
          mp.push_back(x.mp);
          at.push_back(x.attempts);
          re.push_back(x.rearranged);
        }
        const auto cell = [](double ours, double paper) {
          return fmt::format("{:.3g} / {:.3g} ({:.2f})", ours, paper, paper > 0 ? ours / paper : 0);
        };
        std::cout << fmt::format("{:>7} {:>22} {:>24} {:>24} {:>24} {:>22}\n", p.objects,
                                 cell(Mean(d), p.d), cell(Mean(tp), p.tp[k]),
                                 cell(Mean(mp), p.mp[k]), cell(Mean(at), p.attempts[k]),
                                 cell(Mean(re), p.rearranged[k]));
      }
    }
  }

  void PrintTable1(const std::map<int, std::vector<RobotRun>> (&per_robot)[2]) const {
    std::vector<double> graph, search, attempts, executions, mp_per, exec_per;
    for (int k = 0; k < 2; ++k) {
      for (const auto& [n, xs] : per_robot[k]) {
        for (const auto& x : xs) {
          if (x.d > 0) {
            graph.push_back(x.graph_s / x.d);
            search.push_back(x.search_s / x.d);
          }
          attempts.push_back(x.attempts);
          executions.push_back(x.executions);
          if (x.attempts > 0) mp_per.push_back(x.mp / x.attempts);
          if (x.executions > 0) exec_per.push_back(x.exec_sim_s / x.executions);
        }
      }
    }
    const std::vector<double> ours = {Mean(graph),      Mean(search), Mean(attempts),
                                      Mean(executions), Mean(mp_per), Mean(exec_per)};
    std::cout << "\nTable 1, means over every run and robot: ours / paper (ratio); execution "
                 "time is simulated\n";
    for (std::size_t i = 0; i < kPaperTable1.size(); ++i) {
      std::cout << fmt::format("{:<34} {:>10.4g} / {:<8.4g} ({:.3f})\n", kPaperTable1[i].first,
                               ours[i], kPaperTable1[i].second, ours[i] / kPaperTable1[i].second);
    }
  }

  Options o_;
};

}  // namespace

int main(int argc, char** argv) {
  Options o;
  return RunProcess(
      argc, argv,
      {"mrtmp-bench-paper", "bench", "the paper's Table 1 and Table 2, reproduced with mrtmp run"},
      [&](CLI::App& app, CommonOptions&) {
        app.add_option("--sizes", o.sizes, "object counts")->delimiter(',')->capture_default_str();
        app.add_option("--seeds", o.seeds, "seeds per size")->delimiter(',')->capture_default_str();
        app.add_option("--out", o.out_dir, "directory for the runs' reports and logs")
            ->capture_default_str();
        app.add_option("--timeout", o.timeout, "seconds one run may take")->capture_default_str();
        app.add_option("--mrtmp", o.mrtmp, "the mrtmp launcher (default: beside this one)");
        app.add_option("--json", o.json, "also write every run's summary here");
        app.add_option("--run-args", o.extra,
                       "more arguments for every mrtmp run, as one string (e.g. "
                       "\"--corner-deviation 0\")");
      },
      [&](const CommonOptions&) { return std::make_unique<PaperBench>(o); });
}
