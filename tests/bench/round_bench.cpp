// mrtmp-bench-round: the wall time of a whole allocation round over DDS (announce, every
// agent's bids, assignment, every agent's acceptance) in real runs of `mrtmp run` with R
// agent processes, from the allocator's report. Run it in a network namespace of its own
// (deploy/run-isolated.sh), as every DDS process here.
#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>

#include <unistd.h>

#include <fmt/format.h>
#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "bench_stats.h"
#include "mrtmp/common/process.h"
#include "mrtmp/common/report.h"

using namespace mrtmp;

namespace {

struct Options {
  std::string json;
  std::vector<int> robots = {2, 8};
  int objects_per_robot = 8;
  int repetitions = 3;
  std::string mrtmp;  // the launcher; default beside this executable
};

class RoundBench : public Role {
 public:
  explicit RoundBench(Options o) : o_(std::move(o)) {}

  int Run(StopSignal& stop) override {
    nlohmann::json out = nlohmann::json::array();
    std::cout << fmt::format(
        "allocation round over DDS, median of {} runs of mrtmp run (s of wall time)\n",
        o_.repetitions);
    std::cout << fmt::format("{:>6} {:>8} {:>8} {:>8} {:>12} {:>8} {:>10}\n", "agents", "targets",
                             "objects", "bids", "acceptance", "round", "whole run");
    for (int R : o_.robots) {
      std::vector<double> bids, accept, total, whole;
      for (int k = 0; k < o_.repetitions; ++k) {
        if (stop.stop_requested()) return 130;
        const auto dir = std::filesystem::temp_directory_path() /
                         fmt::format("mrtmp-round-bench-{}-{}-{}", ::getpid(), R, k);
        const std::string cmd = fmt::format(
            "'{}' run --robots {} --objects {} --num-targets {} --seed {} --run-dir '{}' "
            "--log-level warn > '{}/out.txt' 2>&1",
            o_.mrtmp, R, R * o_.objects_per_robot, R, k + 1, dir.string(),
            std::filesystem::temp_directory_path().string());
        const auto start = std::chrono::steady_clock::now();
        const int rc = std::system(cmd.c_str());
        whole.push_back(
            std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
        if (rc != 0) {
          std::cerr << "mrtmp run failed (" << rc << "): see " << dir << "\n";
          return 1;
        }
        const auto report = ReadReport(dir / "report.json");
        for (const auto& p : report.at("processes")) {
          if (p.at("name") != "allocator") continue;
          const auto& t = p.at("report").at("round_seconds");
          bids.push_back(t.at("bids"));
          accept.push_back(t.at("acceptance"));
          total.push_back(t.at("total"));
        }
        std::filesystem::remove_all(dir);
      }
      const auto med = [](const std::vector<double>& v) { return bench::Quantile(v, 0.5); };
      std::cout << fmt::format("{:>6} {:>8} {:>8} {:>8.3f} {:>12.3f} {:>8.3f} {:>10.2f}\n", R, R,
                               R * o_.objects_per_robot, med(bids), med(accept), med(total),
                               med(whole));
      out.push_back({{"agents", R},
                     {"targets", R},
                     {"objects", R * o_.objects_per_robot},
                     {"bids_s", med(bids)},
                     {"acceptance_s", med(accept)},
                     {"round_s", med(total)},
                     {"whole_run_s", med(whole)}});
    }
    if (!o_.json.empty()) WriteReport(o_.json, out);
    return 0;
  }

 private:
  static nlohmann::json ReadReport(const std::filesystem::path& path) {
    std::ifstream in(path);
    return nlohmann::json::parse(in);
  }
  Options o_;
};

}  // namespace

int main(int argc, char** argv) {
  Options o;
  o.mrtmp = (std::filesystem::absolute(argv[0]).parent_path() / "mrtmp").string();
  return RunProcess(
      argc, argv, {"mrtmp-bench-round", "bench", "allocation round time over DDS"},
      [&](CLI::App& app, CommonOptions&) {
        app.add_option("--json", o.json, "write the results here");
        app.add_option("--robots", o.robots, "agent counts (comma-separated)")
            ->delimiter(',')
            ->capture_default_str();
        app.add_option("--objects-per-robot", o.objects_per_robot,
                       "objects of the generated scene per robot")
            ->capture_default_str();
        app.add_option("--repetitions", o.repetitions, "runs per agent count")
            ->capture_default_str();
        app.add_option("--mrtmp", o.mrtmp, "the mrtmp launcher")->capture_default_str();
      },
      [&](const CommonOptions&) { return std::make_unique<RoundBench>(o); });
}
