// mrtmp-bench-allocation: the allocation's cost for R robots x T targets on random bids
// (each bid feasible with probability 0.9, its obstacle set drawn from 4 T objects with
// about 5 members), per mode: median time of the repetitions, and for the exact modes the
// share of problems they proved optimal within their node limit.
#include <chrono>
#include <iostream>

#include <fmt/format.h>
#include <CLI/CLI.hpp>

#include "bench_stats.h"
#include "mrtmp/allocator/allocation.h"
#include "mrtmp/common/process.h"
#include "mrtmp/common/report.h"
#include "mrtmp/common/scene_generator.h"

using namespace mrtmp;
using namespace mrtmp::allocator;
using Clock = std::chrono::steady_clock;

namespace {

struct Options {
  std::string json;
  std::vector<int> robots = {2, 4, 8, 16, 32};
  std::vector<int> targets = {2, 8, 32, 128};
  int repetitions = 5;
  long node_limit = AllocationOptions{}.node_limit;
};

AllocationProblem RandomProblem(int R, int T, std::uint64_t seed) {
  SeededRandom rng(seed);
  AllocationProblem p;
  for (int r = 0; r < R; ++r) p.robots.push_back(fmt::format("r{}", r));
  for (int t = 0; t < T; ++t) p.targets.push_back(fmt::format("t{}", t));
  const int objects = 4 * T;
  for (const auto& r : p.robots) {
    for (const auto& t : p.targets) {
      Bid b;
      b.feasible = rng.Uniform() < 0.9;
      const double share = 5.0 / objects;
      for (int o = 0; o < objects; ++o) {
        if (rng.Uniform() < share) b.obstacles.insert(fmt::format("o{}", o));
      }
      p.bids[{r, t}] = std::move(b);
    }
  }
  return p;
}

class AllocationBench : public Role {
 public:
  explicit AllocationBench(Options o) : o_(std::move(o)) {}

  int Run(StopSignal& stop) override {
    nlohmann::json json = nlohmann::json::array();
    std::cout << fmt::format(
        "allocation time (median of {} random problems, one core); exact modes stop at {} nodes\n",
        o_.repetitions, o_.node_limit);
    std::cout << fmt::format("{:>6} {:>7} {:>12} {:>12} {:>8} {:>12} {:>8} {:>12} {:>12}\n",
                             "robots", "targets", "greedy us", "optimal us", "proven",
                             "makespan us", "proven", "U greedy", "U optimal");
    for (int R : o_.robots) {
      for (int T : o_.targets) {
        if (stop.stop_requested()) return 130;
        std::map<AllocationMode, std::vector<double>> times;
        std::map<AllocationMode, int> proven;
        std::vector<double> u_greedy, u_optimal;
        for (int k = 0; k < o_.repetitions; ++k) {
          const AllocationProblem p = RandomProblem(R, T, 1000 * R + 10 * T + k);
          for (AllocationMode mode :
               {AllocationMode::kGreedy, AllocationMode::kOptimal, AllocationMode::kMakespan}) {
            AllocationOptions options;
            options.mode = mode;
            options.seed = k + 1;
            options.node_limit = o_.node_limit;
            const auto start = Clock::now();
            const auto result = Allocate(p, options);
            times[mode].push_back(
                std::chrono::duration<double, std::micro>(Clock::now() - start).count());
            const auto& a = std::get<Assignments>(result);
            proven[mode] += a.proven;
            if (mode == AllocationMode::kGreedy) u_greedy.push_back(a.combined_utility);
            if (mode == AllocationMode::kOptimal) u_optimal.push_back(a.combined_utility);
          }
        }
        const auto med = [&](AllocationMode m) { return bench::Quantile(times[m], 0.5); };
        std::cout << fmt::format(
            "{:>6} {:>7} {:>12.0f} {:>12.0f} {:>7}/{} {:>12.0f} {:>7}/{} {:>12.3f} {:>12.3f}\n", R,
            T, med(AllocationMode::kGreedy), med(AllocationMode::kOptimal),
            proven[AllocationMode::kOptimal], o_.repetitions, med(AllocationMode::kMakespan),
            proven[AllocationMode::kMakespan], o_.repetitions, bench::Quantile(u_greedy, 0.5),
            bench::Quantile(u_optimal, 0.5));
        json.push_back({{"robots", R},
                        {"targets", T},
                        {"greedy_us", med(AllocationMode::kGreedy)},
                        {"optimal_us", med(AllocationMode::kOptimal)},
                        {"optimal_proven", proven[AllocationMode::kOptimal]},
                        {"makespan_us", med(AllocationMode::kMakespan)},
                        {"makespan_proven", proven[AllocationMode::kMakespan]},
                        {"repetitions", o_.repetitions},
                        {"utility_greedy_median", bench::Quantile(u_greedy, 0.5)},
                        {"utility_optimal_median", bench::Quantile(u_optimal, 0.5)}});
      }
    }
    if (!o_.json.empty()) WriteReport(o_.json, json);
    return 0;
  }

 private:
  Options o_;
};

}  // namespace

int main(int argc, char** argv) {
  Options o;
  return RunProcess(
      argc, argv, {"mrtmp-bench-allocation", "bench", "allocation time by robots and targets"},
      [&](CLI::App& app, CommonOptions&) {
        app.add_option("--json", o.json, "write the results here");
        app.add_option("--robots", o.robots, "robot counts (comma-separated)")
            ->delimiter(',')
            ->capture_default_str();
        app.add_option("--targets", o.targets, "target counts (comma-separated)")
            ->delimiter(',')
            ->capture_default_str();
        app.add_option("--repetitions", o.repetitions, "random problems per cell")
            ->capture_default_str();
        app.add_option("--node-limit", o.node_limit, "search nodes of the exact modes")
            ->capture_default_str();
      },
      [&](const CommonOptions&) { return std::make_unique<AllocationBench>(o); });
}
