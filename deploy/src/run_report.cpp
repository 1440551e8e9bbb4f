// The launcher's report merging: the children's reports into the run's, its summary and
// the table `mrtmp run` prints.
#include <algorithm>
#include <filesystem>
#include <map>

#include <fmt/format.h>
#include <fmt/ranges.h>
#include <spdlog/spdlog.h>

#include "mrtmp/common/paths.h"
#include "mrtmp/common/report.h"
#include "mrtmp/common/trace.h"

#include "launcher_internal.h"

namespace mrtmp::deploy {

namespace fs = std::filesystem;

namespace {

bool IsA(const nlohmann::json& v, std::string_view type) {
  if (type == "object") return v.is_object();
  if (type == "array") return v.is_array();
  if (type == "string") return v.is_string();
  if (type == "boolean") return v.is_boolean();
  if (type == "integer") return v.is_number_integer();
  return v.is_number();  // "number"
}

// `r` holds a `type` at `pointer` (a JSON pointer), or may lack it when not `required`.
Check Want(const nlohmann::json& r, const std::string& pointer, std::string_view type,
           bool required = true) {
  const nlohmann::json::json_pointer at(pointer);
  if (!r.contains(at)) {
    return required ? Fails(fmt::format("{}: missing (expected {})", pointer, type)) : Check(Ok{});
  }
  const nlohmann::json& v = r.at(at);
  if (!IsA(v, type)) return Fails(fmt::format("{}: expected {}, found {}", pointer, type, v.type_name()));
  return Ok{};
}

// Every element of the array at `pointer` holds these fields.
Check WantEach(const nlohmann::json& r, const std::string& pointer,
               const std::vector<std::pair<std::string, std::string_view>>& fields,
               bool required = true) {
  const nlohmann::json::json_pointer at(pointer);
  if (!r.contains(at)) return Ok{};
  const nlohmann::json& a = r.at(at);
  for (std::size_t k = 0; k < a.size(); ++k) {
    if (Check c = Want(a, fmt::format("/{}", k), "object"); !c) return Fails(pointer + c.error());
    for (const auto& [field, type] : fields) {
      if (Check c = Want(a[k], field, type, required); !c)
        return Fails(fmt::format("{}/{}{}", pointer, k, c.error()));
    }
  }
  return Ok{};
}

}  // namespace

Check CheckRoleReport(const nlohmann::json& r, const std::string& role) {
  if (!r.is_object()) return Fails(fmt::format("expected an object, found {}", r.type_name()));
  std::vector<Check> checks;
  if (role == "world") {
    checks = {Want(r, "/execution", "object", false),
              Want(r, "/execution/collisions", "array", r.contains("execution"))};
  } else if (role == "allocator") {
    checks = {Want(r, "/outcome", "object", false), Want(r, "/outcome/targets", "object", false),
              Want(r, "/outcome/summary", "string", false),
              Want(r, "/outcome/success", "boolean", false), Want(r, "/target_requests", "array"),
              Want(r, "/allocations", "array"), Want(r, "/bids", "array"),
              WantEach(r, "/allocations", {{"/mode", "string"}})};
    if (r.contains("outcome") && r["outcome"].contains("targets")) {
      for (const auto& [t, v] : r["outcome"]["targets"].items()) {
        const std::string at = "/outcome/targets/" + t;
        checks.push_back(Want(r, at, "object"));
        checks.push_back(Want(r, at + "/status", "string", false));
      }
    }
  } else if (role == "agent" && r.contains("tmp")) {
    checks = {Want(r, "/tmp", "object"), Want(r, "/tmp/last_done_sim_s", "number", false),
              Want(r, "/tmp/tasks", "array"), Want(r, "/tmp/network_depth", "integer"),
              Want(r, "/tmp/task_planning_s", "number"), Want(r, "/tmp/motion_planning_s", "number"),
              Want(r, "/tmp/motion_planning_attempts", "integer"),
              Want(r, "/tmp/objects_rearranged", "integer"),
              Want(r, "/tmp/execution_attempts", "integer"),
              Want(r, "/tmp/execution_sim_s", "number"),
              WantEach(r, "/tmp/tasks", {{"/kind", "string"}, {"/target", "string"}}),
              WantEach(r, "/tmp/tasks", {{"/success", "boolean"}, {"/stopped", "boolean"}}, false)};
  }
  for (const Check& c : checks) {
    if (!c) return c;
  }
  return Ok{};
}

nlohmann::json MergeReports(const Scene& scene, const std::vector<std::string>& agents, int domain,
                            const std::string& run_dir, const std::vector<Started>& started) {
  nlohmann::json robots = nlohmann::json::array();
  for (const auto& r : scene.robots) {
    const auto& p = r.X_WB.translation();
    robots.push_back(
        {{"id", r.id},
         {"description", r.description},
         {"base_position", {p.x(), p.y(), p.z()}},
         {"yaw", Yaw(r.X_WB)},
         {"agent", std::find(agents.begin(), agents.end(), r.id) != agents.end() ? "launched"
                                                                                 : "external"}});
  }
  nlohmann::json report = {{"mrtmp_report", 1},
                           {"domain", domain},
                           {"run_dir", run_dir},
                           {"scene",
                            {{"name", scene.name},
                             {"source", scene.source},
                             {"digest", SceneDigest(scene)},
                             {"objects", scene.objects.size()},
                             {"fixtures", scene.fixtures.size()},
                             {"targets", scene.targets}}},
                           {"robots", robots}};
  nlohmann::json processes = nlohmann::json::array();
  for (const auto& s : started) {
    nlohmann::json p = {{"name", s.name}, {"role", s.role}};
    if (!s.robot.empty()) p["robot"] = s.robot;
    // A report that cannot be read or lacks what the summary needs is kept apart, with
    // why, and left out of the summary.
    try {
      nlohmann::json r = nlohmann::json::parse(ReadFile(s.report));
      if (const Check c = CheckRoleReport(r, s.role); !c) {
        p["report_error"] = fmt::format("{}: {}", s.report, c.error());
        p["report_unusable"] = std::move(r);
      } else {
        p["report"] = std::move(r);
      }
    } catch (const std::exception& e) {
      p["report_error"] = fmt::format("{}: {}", s.report, e.what());
    }
    if (p.contains("report_error")) spdlog::error("{}'s report: {}", s.name, p["report_error"].get<std::string>());
    processes.push_back(std::move(p));
  }
  report["processes"] = processes;
  return report;
}

void Summarise(nlohmann::json& report, double wall_s) {
  const nlohmann::json* world = nullptr;
  const nlohmann::json* allocator = nullptr;
  std::map<std::string, const nlohmann::json*> agents;
  for (const auto& p : report["processes"]) {
    if (!p.contains("report")) continue;
    if (p["role"] == "world") world = &p["report"];
    if (p["role"] == "allocator") allocator = &p["report"];
    if (p["role"] == "agent") agents[p.value("robot", "")] = &p["report"];
  }
  nlohmann::json collisions = nlohmann::json::array();
  if (world && world->contains("execution")) collisions = (*world)["execution"]["collisions"];
  report["collisions"] = collisions.size();
  report["collision_events"] = collisions;
  int picked = 0;
  // The scene's targets, and those added while the run went on (`mrtmp add-targets`).
  std::size_t total = report["scene"]["targets"].size();
  if (allocator && allocator->contains("outcome") && (*allocator)["outcome"].contains("targets")) {
    for (const auto& [t, p] : (*allocator)["outcome"]["targets"].items())
      picked += p.value("status", "") == "picked";
    report["targets"] = (*allocator)["outcome"]["targets"];
    total = std::max(total, report["targets"].size());
  }
  report["targets_picked"] = picked;
  report["targets_total"] = total;
  if (allocator) report["target_requests"] = (*allocator)["target_requests"];
  if (allocator) {
    const auto& allocations = (*allocator)["allocations"];
    report["allocation"] = allocations.empty() ? nlohmann::json() : allocations.back();
    report["allocation_mode"] = allocations.empty() ? nlohmann::json() : allocations.back()["mode"];
    report["obstacle_selection"] = (*allocator)["bids"];
  }
  double makespan = 0;
  for (auto& r : report["robots"]) {
    auto it = agents.find(r["id"].get<std::string>());
    if (it == agents.end() || !it->second->contains("tmp")) continue;
    const auto& t = (*it->second)["tmp"];
    double last = t.value("last_done_sim_s", 0.0);
    makespan = std::max(makespan, last);
    nlohmann::json targets = nlohmann::json::array();
    for (const auto& task : t["tasks"]) {
      if (task.value("kind", "") == "pick") targets.push_back(task["target"]);
    }
    r["targets"] = targets;
    // Tables 1 and 2, under the names the agent reports them by (TmpStatsToJson).
    for (const auto& [key, value] : t.items()) {
      if (key != "last_done_sim_s") r[key] = value;
    }
  }
  report["makespan_s"] = makespan;
  report["wall_s"] = wall_s;
}

void PrintTable(const nlohmann::json& report, std::ostream& out) {
  out << fmt::format("{:<8} {:<14} {:>3} {:>10} {:>10} {:>8} {:>11} {:>6} {:>9}\n", "robot",
                     "picked", "d", "task pl s", "motion s", "attempts", "re-arranged", "execs",
                     "exec s");
  for (const auto& r : report["robots"]) {
    if (!r.contains("network_depth")) {
      out << fmt::format("{:<8} (no agent report)\n", r["id"].get<std::string>());
      continue;
    }
    std::vector<std::string> picked;
    for (const auto& t : r["tasks"]) {
      if (t.value("kind", "") == "pick")
        picked.push_back(t["target"].get<std::string>() + (t.value("success", false) ? ""
                                                           : t.value("stopped", false)
                                                               ? "(stopped)"
                                                               : "(failed)"));
    }
    out << fmt::format("{:<8} {:<14} {:>3} {:>10.3f} {:>10.2f} {:>8} {:>11} {:>6} {:>9.1f}\n",
                       r["id"].get<std::string>(), fmt::format("{}", fmt::join(picked, ",")),
                       r["network_depth"].get<int>(), r["task_planning_s"].get<double>(),
                       r["motion_planning_s"].get<double>(),
                       r["motion_planning_attempts"].get<int>(), r["objects_rearranged"].get<int>(),
                       r["execution_attempts"].get<int>(), r["execution_sim_s"].get<double>());
  }
  out << fmt::format(
      "targets picked {}/{}, collisions {}, makespan {:.1f} s simulated, wall {:.1f} s\n",
      report.value("targets_picked", 0), report.value("targets_total", 0),
      report.value("collisions", 0), report.value("makespan_s", 0.0), report.value("wall_s", 0.0));
  out.flush();
}

// The children's reports merged into the run's, with their exits, the faults, the trace,
// the deployment, the allocator's account and the oracle's verdicts; the verdict and
// summary of `run` are final once this returns.
nlohmann::json Launcher::FinishReport(RunState& run, const nlohmann::json& reach) {
  const auto& started = run.started;
  const Supervisor& supervisor = run.supervisor;
  const auto& faults = run.faults;
  bool& success = run.success;
  std::string& summary = run.summary;
  const int code = run.code;
  for (const auto& s : started) {
    const Child& c = supervisor.children()[s.index];
    // An agent killed during the run (a fault the others covered for) is in `faults`;
    // the allocator's verdict says whether its targets were still picked.
    const bool fault = std::any_of(faults.begin(), faults.end(), [&](const nlohmann::json& f) {
      return f["pid"].get<pid_t>() == c.pid;
    });
    if (fault) continue;
    if (c.status() != 0 && code == kExitOk && success) {
      success = false;
      summary = fmt::format("{} exited with status {}", c.spec.name, c.status());
    }
  }
  nlohmann::json report =
      MergeReports(scene_, agents_, common_.domain_id, options_.run_dir, started);
  for (std::size_t k = 0; k < started.size(); ++k) {
    const Child& c = supervisor.children()[started[k].index];
    report["processes"][k]["pid"] = c.pid;
    report["processes"][k]["exit_status"] = c.status();
    // Those that happened: one granted may have been cancelled or failed to start.
    report["processes"][k]["restarts"] =
        std::count_if(faults.begin(), faults.end(), [&](const nlohmann::json& f) {
          return f.at("process") == c.spec.name && f.contains("restarted_at_s");
        });
    // Of its last incarnation.
    report["processes"][k]["cpu_s"] = c.cpu_s;
    report["processes"][k]["max_rss_mb"] = c.max_rss_kb / 1024.0;
  }
  report["faults"] = faults;
  if (options_.trace) {
    const std::string path = options_.run_dir + "/trace.jsonl";
    try {
      const TraceMerge merged = MergeTraces(run.traces, path);
      report["trace"] = {{"file", path}, {"events", merged.events}, {"skipped", merged.skipped}};
      for (const auto& t : run.traces) fs::remove(t);
    } catch (const std::exception& e) {
      spdlog::error("could not write the trace {}: {}", path, e.what());
    }
  }
  if (options_.deployment) {
    const Deployment& d = *options_.deployment;
    nlohmann::json hosts = nlohmann::json::object();
    for (const auto& h : d.hosts) hosts[h.name] = {{"address", h.address}, {"roles", h.roles}};
    report["deployment"] = {
        {"file", d.file},
        {"discovery", fmt::format("{}:{}", d.Host(d.discovery_host).address, d.discovery_port)},
        {"hosts", hosts}};
    for (std::size_t k = 0; k < started.size(); ++k) {
      const std::string role =
          started[k].robot.empty() ? started[k].role : "agent " + started[k].robot;
      if (const DeploymentHost* h = d.HostOf(role)) report["processes"][k]["host"] = h->name;
    }
  }
  // The allocator's account of the run is the run's summary when it has one.
  for (const auto& p : report["processes"]) {
    if (p["role"] == "allocator" && p.contains("report") && p["report"].contains("outcome")) {
      report["outcome"] = p["report"]["outcome"];
      // The allocator's account says why the run failed better than its exit status.
      const std::string said = p["report"]["outcome"].value("summary", "");
      if (!said.empty() && (summary.empty() || !success)) summary = said;
      if (!p["report"]["outcome"].value("success", false)) success = false;
    }
  }
  Summarise(
      report,
      std::chrono::duration<double>(
          (run.allocator_done ? *run.allocator_done : std::chrono::steady_clock::now()) - run.t0)
          .count());
  if (report.value("collisions", 0) > 0 && success) {
    success = false;
    summary += fmt::format("; but {} collision events", report.value("collisions", 0));
  }
  if (!reach.is_null()) {
    report["reach"] = reach;
    std::vector<std::string> missed;
    for (const auto& [t, v] : reach.items()) {
      if (!report["targets"].contains(t)) continue;
      report["targets"][t]["oracle"] = v;
      if (v.value("feasible", false) && report["targets"][t].value("status", "") != "picked")
        missed.push_back(t);
    }
    if (!missed.empty())
      summary += fmt::format("; oracle-feasible but not picked: {}", fmt::join(missed, ", "));
  }
  report["success"] = success && code == kExitOk;
  report["summary"] = summary;
  return report;
}

}  // namespace mrtmp::deploy
