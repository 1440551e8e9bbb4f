// mrtmp-bench-andor: the cost of searching an AND/OR graph network (paper sec. 3.4: O(n d)
// for d graphs of n nodes) as it deepens. For each depth d the clutter domain is
// instantiated d times (each graph with `--blockers` candidate blockers, the older graphs
// stale as in a run) and the time of one best-first search over the whole network is
// measured: median of the repetitions, per graph, and the ratio to d = 1.
#include <chrono>
#include <iostream>

#include <fmt/format.h>
#include <CLI/CLI.hpp>

#include "bench_stats.h"
#include "mrtmp/common/paths.h"
#include "mrtmp/common/process.h"
#include "mrtmp/common/report.h"
#include "mrtmp/task/and_or_graph.h"

using namespace mrtmp;
using Clock = std::chrono::steady_clock;

namespace {

struct Options {
  std::string json;
  std::vector<int> depths = {1, 2, 4, 8, 16, 32, 64, 128, 256};
  int blockers = 8;
  int repetitions = 2000;
};

class AndOrBench : public Role {
 public:
  explicit AndOrBench(Options o) : o_(std::move(o)) {}

  int Run(StopSignal& stop) override {
    const task::Domain domain = task::Domain::Load(DataDir() / "domains" / "clutter.yaml",
                                                   {{"pick", 1}, {"place", 1}, {"home", 0}});
    task::Bindings b = {{"target", {"t"}}, {"blocker", {}}};
    for (int k = 0; k < o_.blockers; ++k) b["blocker"].push_back(fmt::format("o{}", k));
    nlohmann::json rows = nlohmann::json::array();
    std::cout << fmt::format(
        "network search over d graphs of the clutter domain, {} blockers each ({} arcs per "
        "graph); median of {} searches, one core\n",
        o_.blockers, task::AugmentedGraph(domain, b).arcs().size(), o_.repetitions);
    std::cout << fmt::format("{:>5} {:>12} {:>14} {:>14} {:>10}\n", "d", "search us",
                             "per graph us", "arcs examined", "vs d=1");
    double base = 0;
    for (int d : o_.depths) {
      if (stop.stop_requested()) break;
      task::Network net(domain);
      for (int g = 0; g < d; ++g) net.Augment(b, "bench");
      std::vector<double> us;
      std::uint64_t arcs = 0;
      for (int r = 0; r < o_.repetitions; ++r) {
        const auto before = net.arcs_examined();
        const auto t0 = Clock::now();
        const auto c = net.Next();
        us.push_back(std::chrono::duration<double, std::micro>(Clock::now() - t0).count());
        arcs = net.arcs_examined() - before;
        if (!c) return kExitFailure;  // the newest graph always has its entry open
      }
      const auto s = bench::Summarise(us);
      if (base == 0) base = s.median;
      std::cout << fmt::format("{:>5} {:>12.3f} {:>14.4f} {:>14} {:>10.1f}\n", d, s.median,
                               s.median / d, arcs, s.median / base);
      rows.push_back({{"depth", d},
                      {"search_us", bench::ToJson(s)},
                      {"per_graph_us", s.median / d},
                      {"arcs_examined", arcs}});
    }
    if (!o_.json.empty()) WriteReport(o_.json, {{"andor_search", rows}});
    return kExitOk;
  }

 private:
  Options o_;
};

}  // namespace

int main(int argc, char** argv) {
  Options o;
  return RunProcess(
      argc, argv, {"mrtmp-bench-andor", "bench", "AND/OR graph network search cost against depth"},
      [&](CLI::App& app, CommonOptions&) {
        app.add_option("--depths", o.depths, "network depths")->capture_default_str();
        app.add_option("--blockers", o.blockers, "candidate blockers per graph")
            ->check(CLI::Range(0, 1000))
            ->capture_default_str();
        app.add_option("--repetitions", o.repetitions, "searches per depth")
            ->check(CLI::Range(1, 1000000))
            ->capture_default_str();
        app.add_option("--json", o.json, "also write the table here");
      },
      [&](const CommonOptions&) { return std::make_unique<AndOrBench>(o); });
}
