// mrtmp-bench-clutter: picks in clutter this project's scene generator did not lay out.
// A layout generator of its own (uniform random placement with a minimum gap, cans and
// boxes of random sizes and yaws, any count) fills the paper's table with its two Pandas
// (the statics of the generated paper scene) at each density; 4 targets per scene are
// drawn among the objects the feasibility oracle finds pickable and deliverable anywhere
// on the table; every scene is a full `mrtmp run --scene` (world, allocator and agents as
// processes over DDS). Per density, pooled over the seeds: targets picked against
// oracle-feasible ones, failures by cause, objects re-arranged and knocked over,
// makespan and wall time.
//
// It starts DDS processes: run it in a private network namespace,
//   deploy/run-isolated.sh build/bin/mrtmp-bench-clutter [--densities 16,32] [--seeds 1-8]
// Exits non-zero when --require-all is given and some oracle-feasible target was not
// picked, or a run had a collision.
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <iostream>
#include <chrono>
#include <map>

#include <fmt/format.h>
#include <CLI/CLI.hpp>
#include <spdlog/spdlog.h>

#include "bench_run.h"
#include "bench_stats.h"
#include "mrtmp/agents/feasibility_oracle.h"
#include "mrtmp/common/paths.h"
#include "mrtmp/common/process.h"
#include "mrtmp/common/report.h"
#include "mrtmp/common/scene_generator.h"

namespace fs = std::filesystem;
using namespace mrtmp;
using json = nlohmann::json;
using bench::MrtmpRun;
using bench::RunMrtmp;

namespace {

struct Options {
  std::vector<int> densities = {16, 32, 48, 64, 96};
  std::vector<int> seeds = {1, 2, 3, 4, 5, 6, 7, 8};
  int targets = 4;
  double min_gap = 0.012;      ///< m between footprints
  double box_fraction = 0.35;  ///< share of boxes
  std::string out_dir = "/tmp/mrtmp-bench-clutter";
  std::string json;
  double timeout = 900;
  bool require_all = false;
  std::string mrtmp;  // default: beside this executable
};

// The layout generator's own random numbers (xorshift64*, not the scene generator's
// splitmix64), seeded apart from it.
class Rng {
 public:
  explicit Rng(std::uint64_t seed) : s_(seed * 0x9E3779B97F4A7C15ull + 0x632BE59BD9B4E019ull) {
    if (s_ == 0) s_ = 1;
  }
  double Uniform(double lo, double hi) {
    s_ ^= s_ >> 12;
    s_ ^= s_ << 25;
    s_ ^= s_ >> 27;
    const std::uint64_t x = s_ * 0x2545F4914F6CDD1Dull;
    return lo + (hi - lo) * static_cast<double>(x >> 11) / 9007199254740992.0;
  }

 private:
  std::uint64_t s_;
};

// The radius of an object's footprint disc (a box's circumscribed circle).
double FootprintRadius(const Shape& s) {
  return s.kind == Shape::Kind::kBox ? std::hypot(s.box_size.x(), s.box_size.y()) / 2 : s.radius;
}

// `n` cans and boxes placed uniformly at random on the table, each at least `gap` from
// every other (footprint discs) and from the table's edge. Throws when they do not fit.
std::vector<SceneObject> Layout(const Table& table, int n, std::uint64_t seed, double gap,
                                double box_fraction) {
  Rng rng(seed);
  std::vector<SceneObject> out;
  for (int tries = 0; static_cast<int>(out.size()) < n; ++tries) {
    if (tries > 200000)
      throw ConfigError("clutter bench", "density", std::to_string(n),
                        fmt::format("only {} objects fit on the table", out.size()));
    SceneObject o;
    o.id = fmt::format("c{}", out.size() + 1);
    o.mass = 0.2;
    const double height = rng.Uniform(0.10, 0.14);
    if (rng.Uniform(0, 1) < box_fraction) {
      o.shape = Shape::Box(rng.Uniform(0.04, 0.06), rng.Uniform(0.04, 0.06), height);
    } else {
      o.shape = Shape::Cylinder(rng.Uniform(0.025, 0.035), height);
    }
    const double r = FootprintRadius(o.shape);
    const double hx = table.size_x / 2 - r - gap, hy = table.size_y / 2 - r - gap;
    const Eigen::Vector3d p_T(rng.Uniform(-hx, hx), rng.Uniform(-hy, hy), height / 2);
    const double yaw = rng.Uniform(-M_PI, M_PI);
    const Eigen::Vector3d p_W = table.X_WT * p_T;
    const bool free = std::all_of(out.begin(), out.end(), [&](const SceneObject& other) {
      return (other.X_WO.translation() - p_W).head<2>().norm() >=
             r + FootprintRadius(other.shape) + gap;
    });
    if (!free) continue;
    o.X_WO = MakePose(p_W, 0, 0, yaw + std::atan2(table.X_WT.rotation()(1, 0),
                                                  table.X_WT.rotation()(0, 0)));
    out.push_back(o);
  }
  return out;
}

struct Density {
  int scenes = 0, feasible = 0, picked = 0, collisions = 0, runs_failed = 0;
  int rearranged = 0, knocked_over = 0, cached = 0, no_targets = 0;
  std::map<std::string, int> causes;
  std::vector<double> makespan, wall;
  std::vector<std::string> unpicked;  // scene/target: reason
};

// A number of a report that may be missing or null.
double Number(const json& j, const char* key) {
  return j.is_object() && j.contains(key) && j[key].is_number() ? j[key].get<double>() : 0.0;
}

// A short name for a failure reason: its first clause, without object ids and numbers.
std::string Cause(const std::string& reason) {
  std::string c = reason.substr(0, reason.find(';'));
  std::string out;
  bool skip = false;
  for (std::size_t k = 0; k < c.size() && out.size() < 70; ++k) {
    const char ch = c[k];
    const bool id_start = (ch == 'c' || ch == 'r' || ch == 'o') && k + 1 < c.size() &&
                          std::isdigit(static_cast<unsigned char>(c[k + 1])) &&
                          (k == 0 || !std::isalpha(static_cast<unsigned char>(c[k - 1])));
    if (id_start || std::isdigit(static_cast<unsigned char>(ch)) || ch == '.' || ch == '-') {
      if (!skip) out += '#';
      skip = true;
      continue;
    }
    skip = false;
    out += ch;
  }
  return out;
}

class ClutterBench : public Role {
 public:
  explicit ClutterBench(Options o) : o_(std::move(o)) {}

  int Run(StopSignal& stop) override {
    if (o_.mrtmp.empty()) o_.mrtmp = (ExecutableDir() / "mrtmp").string();
    fs::create_directories(o_.out_dir);
    // The paper's table, its two Pandas and their safe regions.
    ClutterOptions paper;
    paper.objects = 4;
    paper.num_targets = 1;
    const Scene statics = [&] {
      Scene s = GenerateClutterScene(paper);
      s.objects.clear();
      s.targets.clear();
      s.name = "clutter_bench";
      return s;
    }();
    std::map<int, Density> by;
    std::vector<json> runs;
    for (int n : o_.densities) {
      for (int seed : o_.seeds) {
        if (stop.stop_requested()) return 128 + stop.signal_number();
        const std::string tag = fmt::format("{}-objects-seed-{}", n, seed);
        const std::string dir = o_.out_dir + "/" + tag;
        Density& d = by[n];
        Scene scene = statics;
        scene.name = "clutter_bench_" + tag;
        scene.objects = Layout(scene.tables.front(), n, 1000003ull * n + seed, o_.min_gap,
                               o_.box_fraction);
        // Targets: oracle-feasible objects, in the layout's own random order.
        std::vector<std::string> order;
        for (const auto& o : scene.objects) order.push_back(o.id);
        Rng pick(7919ull * seed + n);
        for (std::size_t k = order.size(); k > 1; --k) {
          const auto j = static_cast<std::size_t>(pick.Uniform(0, static_cast<double>(k)));
          std::swap(order[k - 1], order[std::min(j, k - 1)]);
        }
        agents::FeasibilityOracle oracle(scene);
        std::map<std::string, std::string> infeasible;
        const auto oracle_start = std::chrono::steady_clock::now();
        for (const auto& id : order) {
          if (static_cast<int>(scene.targets.size()) >= o_.targets) break;
          spdlog::debug("{}: oracle on {}", tag, id);
          const auto t = oracle.CheckTarget(id);
          if (t.feasible) {
            scene.targets.push_back(id);
          } else {
            infeasible[id] = t.reason;
          }
        }
        spdlog::info("{}: targets [{}] ({} objects checked by the oracle in {:.1f} s)", tag,
                     fmt::join(scene.targets, ","), scene.targets.size() + infeasible.size(),
                     std::chrono::duration<double>(std::chrono::steady_clock::now() - oracle_start)
                         .count());
        ++d.scenes;
        if (scene.targets.empty()) {
          ++d.no_targets;
          std::cout << fmt::format("{:<24} no oracle-feasible object\n", tag);
          continue;
        }
        fs::create_directories(o_.out_dir);
        const std::string scene_file = dir + ".scene.yaml";
        WriteFileAtomically(scene_file, SceneToYaml(scene));
        const MrtmpRun run = RunMrtmp(o_.mrtmp, fmt::format("--scene '{}'", scene_file), dir,
                                      o_.timeout);
        d.feasible += static_cast<int>(scene.targets.size());
        json entry = {{"objects", n}, {"seed", seed}, {"targets", scene.targets},
                      {"scene", scene_file}, {"oracle_infeasible_checked", infeasible.size()}};
        if (!run.no_report.empty()) {
          ++d.runs_failed;
          d.causes["no report"] += static_cast<int>(scene.targets.size());
          entry["no_report"] = run.no_report;
          std::cout << fmt::format("{:<24} no report ({}); see {}.log\n", tag, run.no_report, dir);
          runs.push_back(entry);
          continue;
        }
        json r = run.report;  // a copy: operator[] of a key it lacks gives null
        const int picked = r.value("targets_picked", 0);
        d.picked += picked;
        d.collisions += r.value("collisions", 0);
        d.makespan.push_back(r.value("makespan_s", 0.0));
        d.wall.push_back(r.value("wall_s", 0.0));
        for (const auto& rb : r["robots"]) {
          d.rearranged += static_cast<int>(Number(rb, "objects_rearranged"));
          d.cached += static_cast<int>(Number(rb, "motion_queries_cached"));
        }
        int knocked = 0;
        for (const auto& p : r["processes"]) {
          if (p.value("role", "") != "world" || !p.contains("report") || !p["report"].is_object())
            continue;
          const json objects = p["report"].value("objects", json::object());
          for (const auto& [id, o] : objects.items()) knocked += Number(o, "tilt") > 0.2;
        }
        d.knocked_over += knocked;
        std::vector<std::string> failures;
        for (const auto& [id, t] : r["targets"].items()) {
          if (t.value("status", "") == "picked") continue;
          const std::string reason =
              t["reason"].is_string() ? t["reason"].get<std::string>() : "(no reason)";
          d.causes[Cause(reason)] += 1;
          d.unpicked.push_back(fmt::format("{} {}: {}", tag, id, reason.substr(0, 300)));
          failures.push_back(id);
        }
        const bool ok = picked == static_cast<int>(scene.targets.size()) &&
                        r.value("collisions", 0) == 0;
        std::cout << fmt::format(
            "{:<24} {:<6} picked {}/{} collisions {} re-arranged {} knocked over {} makespan "
            "{:.0f} s wall {:.1f} s{}\n",
            tag, ok ? "ok" : "MISSED", picked, scene.targets.size(), r.value("collisions", 0),
            [&] {
              int k = 0;
              for (const auto& rb : r["robots"]) k += static_cast<int>(Number(rb, "objects_rearranged"));
              return k;
            }(),
            knocked, r.value("makespan_s", 0.0), r.value("wall_s", 0.0),
            failures.empty() ? "" : fmt::format(" (unpicked {})", fmt::join(failures, ",")));
        std::cout.flush();
        entry.update({{"picked", picked},
                      {"collisions", r["collisions"]},
                      {"knocked_over", knocked},
                      {"makespan_s", r["makespan_s"]},
                      {"wall_s", r["wall_s"]},
                      {"summary", r["summary"]},
                      {"targets_report", r["targets"]}});
        runs.push_back(entry);
      }
    }
    return Summarise(by, runs);
  }

 private:
  int Summarise(const std::map<int, Density>& by, const std::vector<json>& runs) const {
    std::cout << fmt::format(
        "\n{:>7} {:>6} {:>16} {:>11} {:>12} {:>13} {:>13} {:>12} {:>10}\n", "objects", "scenes",
        "picked/feasible", "collisions", "re-arranged", "knocked over", "makespan [s]",
        "wall [s]", "cached");
    bool all = true;
    json table = json::array();
    for (const auto& [n, d] : by) {
      // Nothing to check is no pass: a scene without an oracle-feasible target fails it.
      all = all && d.picked == d.feasible && d.collisions == 0 && d.no_targets == 0 &&
            d.runs_failed == 0 && d.feasible > 0;
      std::cout << fmt::format("{:>7} {:>6} {:>16} {:>11} {:>12} {:>13} {:>13.0f} {:>12.1f} {:>10}\n",
                               n, d.scenes, fmt::format("{}/{}", d.picked, d.feasible),
                               d.collisions, d.rearranged, d.knocked_over,
                               bench::Quantile(d.makespan, 0.5), bench::Quantile(d.wall, 0.5), d.cached);
      table.push_back({{"objects", n},
                       {"scenes", d.scenes},
                       {"feasible", d.feasible},
                       {"picked", d.picked},
                       {"collisions", d.collisions},
                       {"rearranged", d.rearranged},
                       {"knocked_over", d.knocked_over},
                       {"median_makespan_s", bench::Quantile(d.makespan, 0.5)},
                       {"median_wall_s", bench::Quantile(d.wall, 0.5)},
                       {"cached_queries", d.cached},
                       {"failure_causes", d.causes},
                       {"unpicked", d.unpicked}});
    }
    std::cout << "(makespan and wall time: medians over the scenes; re-arranged, knocked over "
                 "and cached queries: totals)\n";
    for (const auto& [n, d] : by) {
      for (const auto& [cause, k] : d.causes) std::cout << fmt::format("{:>7} {:>3} x {}\n", n, k, cause);
      for (const auto& u : d.unpicked) std::cout << "        " << u << "\n";
    }
    if (!o_.json.empty()) WriteReport(o_.json, {{"densities", table}, {"runs", runs}});
    return !o_.require_all || all ? kExitOk : kExitFailure;
  }

  Options o_;
};

}  // namespace

int main(int argc, char** argv) {
  Options o;
  return RunProcess(
      argc, argv,
      {"mrtmp-bench-clutter", "bench",
       "picks in clutter laid out by a generator of its own, against the feasibility oracle"},
      [&](CLI::App& app, CommonOptions&) {
        app.add_option("--densities", o.densities, "objects per scene")
            ->delimiter(',')
            ->capture_default_str();
        app.add_option("--seeds", o.seeds, "layout seeds per density")
            ->delimiter(',')
            ->capture_default_str();
        app.add_option("--targets", o.targets, "targets per scene, among oracle-feasible objects")
            ->check(CLI::Range(1, 32))
            ->capture_default_str();
        app.add_option("--min-gap", o.min_gap, "m between the objects' footprints")
            ->check(CLI::Range(0.0, 0.1))
            ->capture_default_str();
        app.add_option("--box-fraction", o.box_fraction, "share of boxes among the objects")
            ->check(CLI::Range(0.0, 1.0))
            ->capture_default_str();
        app.add_option("--out", o.out_dir, "directory for the scenes, reports and logs")
            ->capture_default_str();
        app.add_option("--timeout", o.timeout, "seconds one run may take")->capture_default_str();
        app.add_flag("--require-all", o.require_all,
                     "exit non-zero unless every oracle-feasible target is picked with zero "
                     "collisions");
        app.add_option("--mrtmp", o.mrtmp, "the mrtmp launcher (default: beside this one)");
        app.add_option("--json", o.json, "also write the table and every run here");
      },
      [&](const CommonOptions&) { return std::make_unique<ClutterBench>(o); });
}
