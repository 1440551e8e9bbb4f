#pragma once

// The launcher's parts shared by its source files (not installed): one run's state, the
// progress line, and the report merging (run_report.cpp).

#include <chrono>
#include <iostream>
#include <optional>
#include <ostream>
#include <regex>
#include <string>
#include <vector>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "mrtmp/common/error.h"
#include "mrtmp/common/process.h"
#include "mrtmp/common/scene.h"
#include "mrtmp/deploy/launcher.h"
#include "mrtmp/deploy/restart_policy.h"
#include "mrtmp/deploy/supervisor.h"

namespace mrtmp::deploy {

// A child and what the launcher knows about it.
struct Started {
  std::string name;
  std::string role;
  std::string robot;
  std::string report;
  std::size_t index = 0;
};

// Progress on a terminal: one line under the streamed logs, redrawn in place.
class ProgressLine {
 public:
  // Off (the default), Draw shows nothing; the logs stream as they are.
  void Enable(bool on) { on_ = on; }

  // Every streamed log line: a pick counts; the line takes the progress line's place.
  void Saw(const std::string& line) {
    static const std::regex kPicked(R"(\[allocator\] \S+ picked \S+ \((\d+) re-arranged)");
    std::smatch m;
    if (std::regex_search(line, m, kPicked)) {
      ++picked_;
      rearranged_ += std::stoi(m[1]);
    }
    if (shown_) {
      std::cout << "\r\033[K";
      shown_ = false;
    }
  }
  void Draw(double elapsed_s, std::size_t targets) {
    if (!on_) return;
    const std::string now =
        fmt::format("[mrtmp] {:.0f} s: picked {} of {} targets, {} objects re-arranged", elapsed_s,
                    picked_, targets, rearranged_);
    if (shown_ && now == text_) return;
    std::cout << "\r\033[K" << now << std::flush;
    text_ = now;
    shown_ = true;
  }
  void Clear() {
    if (shown_) std::cout << "\r\033[K" << std::flush;
    shown_ = false;
  }

 private:
  bool on_ = false;
  int picked_ = 0;
  int rearranged_ = 0;
  bool shown_ = false;
  std::string text_;
};

// One run's children, what became of them, and its verdict so far.
struct Launcher::RunState {
  explicit RunState(const std::vector<std::string>& restart) : policy(restart) {}
  ProgressLine progress;
  // A deployment's discovery server, on its host, for as long as the run lasts.
  Supervisor discovery{std::cout};
  // Declared after what its line hook uses, so destroyed before it.
  Supervisor supervisor{std::cout};
  std::vector<Started> started;
  std::vector<std::string> traces;       // each role's trace file
  std::vector<std::string> common_args;  // every role's DDS options
  RestartPolicy policy;
  nlohmann::json faults = nlohmann::json::array();
  std::chrono::steady_clock::time_point t0 = std::chrono::steady_clock::now();
  std::optional<std::chrono::steady_clock::time_point> allocator_done;
  bool success = false;
  std::string summary;
  int code = kExitOk;
};

// Whether a role's report (`role`: world, allocator or agent) holds, with their types,
// the fields the run's summary reads; why not, naming the field (a JSON pointer).
Check CheckRoleReport(const nlohmann::json& report, const std::string& role);

// The run's report: the scene, the robots, and every process with its own report (or,
// for one that cannot be read or fails CheckRoleReport, "report_error" and the report as
// read under "report_unusable").
nlohmann::json MergeReports(const Scene& scene, const std::vector<std::string>& agents, int domain,
                            const std::string& run_dir, const std::vector<Started>& started);

// The run's results at the top of the report (the paper's Table 1 and Table 2 per robot),
// from the roles' own reports.
void Summarise(nlohmann::json& report, double wall_s);

// The per-robot table and the outcome line `mrtmp run` prints.
void PrintTable(const nlohmann::json& report, std::ostream& out);

}  // namespace mrtmp::deploy
