#pragma once

// One whole run of `mrtmp run` for the run-level benches (paper_bench, scale_bench).

#include <cstdlib>
#include <filesystem>
#include <string>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "mrtmp/common/paths.h"

namespace mrtmp::bench {

struct MrtmpRun {
  int status = -1;        ///< of `mrtmp run`
  nlohmann::json report;  ///< its report.json; null when there is none
  std::string no_report;  ///< why there is no report
  /// The run did its job: exit 0, success, every target picked, no collision.
  bool ok() const {
    return status == 0 && report.value("success", false) && report.value("collisions", 1) == 0 &&
           report.value("targets_picked", 0) == report.value("targets_total", -1);
  }
};

/// `mrtmp run ARGS` with its run directory `dir` (emptied first), its report in
/// `dir`/report.json and its output in `dir`.log.
inline MrtmpRun RunMrtmp(const std::string& mrtmp, const std::string& args, const std::string& dir,
                         double timeout) {
  std::filesystem::remove_all(dir);
  const std::string cmd = fmt::format(
      "'{}' run {} --run-dir '{}' --report '{}/report.json' --timeout {} > '{}.log' 2>&1", mrtmp,
      args, dir, dir, timeout, dir);
  MrtmpRun r;
  r.status = std::system(cmd.c_str());
  try {
    r.report = nlohmann::json::parse(ReadFile(dir + "/report.json"));
  } catch (const std::exception& e) {
    r.no_report = e.what();
  }
  return r;
}

}  // namespace mrtmp::bench
