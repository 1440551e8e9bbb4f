#include "allocator_node.h"

#include <algorithm>

#include <fmt/format.h>
#include <fmt/ranges.h>

#include "mrtmp/wire/allocation.h"
#include "mrtmp/wire/convert.h"
#include "mrtmp/wire/run_status.h"
#include "mrtmp/wire/scene_info.h"
#include "mrtmp/common/report.h"
#include "mrtmp/msg/topics.h"

namespace mrtmp::allocator {

AllocatorNode::AllocatorNode(const CommonOptions& common, const AllocatorOptions& options)
    : common_(common),
      options_(options),
      runs_(options.coordinator),
      started_at_(NowIso8601()),
      trace_(std::make_unique<TraceWriter>(common.trace_path, "allocator")) {
  identity_ = {msg::SCHEMA_VERSION, msg::ROLE_ALLOCATOR, "allocator", RandomIncarnation()};
  if (!options_.journal.empty()) {
    const auto [records, warning] = Journal::Read(options_.journal);
    if (!warning.empty()) spdlog::warn("{}", warning);
    const nlohmann::json* state = nullptr;
    for (const auto& r : records) {
      const std::string kind = r.value("kind", "");
      if (kind == "state") state = &r;
      if (kind == "report") {
        const std::string key = r.value("key", "");
        nlohmann::json* list = key == "announcements"     ? &announcements_
                               : key == "bids"            ? &bids_
                               : key == "allocations"     ? &allocations_
                               : key == "target_requests" ? &target_requests_
                                                          : nullptr;
        if (list) list->push_back(r["entry"]);
      }
    }
    if (state) {
      try {
        runs_.Restore((*state)["state"], Now());
      } catch (const std::exception& e) {
        throw ConfigError(options_.journal, "state", "", e.what());
      }
      journaled_state_ = (*state)["state"].dump();
      resumed_ = true;
      // Acknowledgements still on the durable topic answer the dead allocator's publication.
      allocation_stamp_ns_ = dds::detail::NowNs();
      spdlog::warn("resumed from journal {}: phase {}, round {}, allocation epoch {}",
                   options_.journal, RunPhaseName(runs_.phase()), runs_.round_id(), runs_.epoch());
    }
    journal_ = std::make_unique<Journal>(options_.journal);
  }
  // Off the network until every reader and writer is made (Participant::Options).
  dds::Participant::Options participant =
      dds::ParticipantOptionsFor(common, "mrtmp-allocator", dds::SecurityIdentity("allocator"));
  participant.start_enabled = false;
  participant_ = std::make_unique<dds::Participant>(participant);
  run_writer_ = std::make_unique<dds::Writer<msg::RunStatusPubSubType>>(
      *participant_, topic::RUN_STATUS, identity_);
  announce_writer_ = std::make_unique<dds::Writer<msg::TargetAnnouncementPubSubType>>(
      *participant_, topic::ALLOC_ANNOUNCE, identity_);
  scene_reader_ = std::make_unique<dds::Reader<msg::SceneInfoPubSubType>>(
      *participant_, topic::WORLD_SCENE, dds::ReaderChecks{msg::SCHEMA_VERSION, {msg::ROLE_WORLD}},
      [this](const msg::SceneInfo& s, const auto&) {
        std::vector<std::string> robots, targets;
        std::set<std::string> objects;
        for (const auto& r : s.robots()) robots.push_back(r.robot_id().to_string());
        for (const auto& t : s.target_ids()) targets.push_back(t.to_string());
        for (const auto& o : s.object_ids()) objects.insert(o.to_string());
        // The robots' work cells (the table nearest each base) and the objects'.
        WorkCells cells;
        const Scene cell_scene = wire::DecodeScene(s);
        if (cell_scene.tables.size() > 1) {
          for (const SceneRobot& robot : cell_scene.robots) cells.robots[robot.id] = cell_scene.CellOf(robot);
          for (std::size_t i = 0; i < s.object_ids().size() && i < s.object_cells().size(); ++i)
            cells.objects[s.object_ids()[i].to_string()] = s.object_cells()[i].to_string();
          for (const auto& t : s.tables()) {
            if (t.scene_digest().size() > 0)
              cells.digests[t.id().to_string()] = t.scene_digest().to_string();
          }
        }
        std::lock_guard<std::mutex> lock(mutex_);
        if (runs_.phase() == RunPhase::kWaitingForWorld) {
          scene_name_ = s.scene_name().to_string();
          spdlog::info("the world serves scene '{}': robots {}, targets {}", scene_name_,
                       fmt::join(robots, ","), fmt::join(targets, ","));
        }
        runs_.OnScene(robots, targets, objects, s.scene_digest().to_string(), Now(),
                      std::move(cells));
      },
      nullptr, wire::CheckSceneInfo);
  agent_reader_ = std::make_unique<dds::Reader<msg::AgentStatusPubSubType>>(
      *participant_, topic::AGENT_STATUS, dds::ReaderChecks{msg::SCHEMA_VERSION, {msg::ROLE_AGENT}},
      [this](const msg::AgentStatus& m, const auto&) {
        const AgentStatusReport s = wire::DecodeAgentStatus(m);
        std::lock_guard<std::mutex> lock(mutex_);
        const auto agents = runs_.agents();
        const auto known = agents.find(s.robot_id);
        if (known != agents.end() && known->second.epoch != s.epoch) {
          // Restarted within the lease: the old process is gone all the same.
          spdlog::warn("agent {} is gone: a new process (epoch {}) replaces epoch {}", s.robot_id,
                       s.epoch, known->second.epoch);
        }
        runs_.OnAgent({s.robot_id, s.epoch, s.scene_complete, s.scene_digest, s.last_round,
                       s.activity == AgentActivity::kBidding},
                      Now());
      },
      [this](const msg::AgentStatus& last, bool) {
        std::lock_guard<std::mutex> lock(mutex_);
        if (runs_.phase() == RunPhase::kFinished) {
          spdlog::info("agent {} has left", last.robot_id().to_string());
        } else {
          spdlog::warn("agent {} is gone", last.robot_id().to_string());
        }
        runs_.OnAgentLost(last.robot_id().to_string(), Now());
      },
      wire::CheckOwnRobot<msg::AgentStatus>);
  assignment_writer_ = std::make_unique<dds::Writer<msg::AssignmentSetPubSubType>>(
      *participant_, topic::ALLOC_ASSIGNMENT, identity_);
  const dds::ReaderChecks from_agents{msg::SCHEMA_VERSION, {msg::ROLE_AGENT}};
  bid_reader_ = std::make_unique<dds::Reader<msg::BidPubSubType>>(
      *participant_, topic::ALLOC_BID, from_agents,
      [this](const msg::Bid& m, const auto&) {
        const ObstacleBid b = wire::DecodeBid(m);
        Bid bid;
        bid.feasible = b.feasible;
        bid.obstacles.insert(b.obstacles.begin(), b.obstacles.end());
        std::lock_guard<std::mutex> lock(mutex_);
        if (const Check taken = runs_.OnBid(b.robot, b.round, b.target, bid); !taken) {
          ++bids_refused_;
          spdlog::warn("bid of {} for {} refused: {}", b.robot, b.target, taken.error());
          return;
        }
        nlohmann::json triangle = nlohmann::json::array();
        for (const auto& p : b.triangle) triangle.push_back({p.x(), p.y()});
        unjournaled_.push_back({"bids",
                                {{"round", b.round},
                                 {"robot", b.robot},
                                 {"target", b.target},
                                 {"feasible", b.feasible},
                                 {"alpha", b.alpha},
                                 {"beta", b.beta},
                                 {"obstacles", bid.obstacles},
                                 {"triangle", triangle},
                                 {"inflation", b.inflation},
                                 {"reason", b.reason}}});
        bids_.push_back(unjournaled_.back().second);
        trace_->Write("bid", bids_.back());
      },
      dds::Reader<msg::BidPubSubType>::OnGone{}, wire::CheckOwnRobot<msg::Bid>);
  ack_reader_ = std::make_unique<dds::Reader<msg::AssignmentAckPubSubType>>(
      *participant_, topic::ALLOC_ACK, from_agents,
      [this](const msg::AssignmentAck& m, const auto&) {
        const AssignmentAcknowledgement a = wire::DecodeAck(m);
        std::lock_guard<std::mutex> lock(mutex_);
        // An acknowledgement older than the allocation (a durable sample from before a
        // restart of this allocator) is not one.
        if (m.header().stamp_ns() < allocation_stamp_ns_) return;
        runs_.OnAck(a.robot, a.allocation_epoch, a.agent_epoch);
      },
      dds::Reader<msg::AssignmentAckPubSubType>::OnGone{},
      wire::CheckOwnRobot<msg::AssignmentAck>);
  progress_reader_ = std::make_unique<dds::Reader<msg::TaskProgressPubSubType>>(
      *participant_, topic::TASK_PROGRESS, from_agents,
      [this](const msg::TaskProgress& m, const auto&) {
        using P = RunCoordinator::Progress;
        const TaskProgressReport p = wire::DecodeProgress(m);
        P state = P::kActive;
        if (p.state == TaskProgressReport::State::kPicked) state = P::kPicked;
        if (p.state == TaskProgressReport::State::kFailed) state = P::kFailed;
        std::lock_guard<std::mutex> lock(mutex_);
        // Progress older than the allocation it answers (a durable sample from before a
        // restart) is not news.
        if (m.header().stamp_ns() < allocation_stamp_ns_ && state == P::kActive) return;
        if (const Check taken = runs_.OnProgress(p.robot, p.target, state, p.reason, p.removed,
                                                 static_cast<int>(p.depth), Now());
            !taken) {
          ++progress_refused_;
          spdlog::warn("progress of {} for {} refused: {}", p.robot, p.target, taken.error());
          return;
        }
        if (state == P::kPicked) {
          spdlog::info("{} picked {} ({} re-arranged: {})", p.robot, p.target, p.removed.size(),
                       fmt::join(p.removed, ","));
          trace_->Write("picked",
                        {{"robot", p.robot}, {"target", p.target}, {"rearranged", p.removed}});
        } else if (state == P::kFailed) {
          spdlog::warn("{} could not pick {}: {}", p.robot, p.target, p.reason);
          trace_->Write("failed", {{"robot", p.robot}, {"target", p.target}, {"reason", p.reason}});
        }
      },
      dds::Reader<msg::TaskProgressPubSubType>::OnGone{},
      wire::CheckOwnRobot<msg::TaskProgress>);
  reply_writer_ = std::make_unique<dds::Writer<msg::TargetReplyPubSubType>>(
      *participant_, topic::ALLOC_TARGET_REPLY, identity_);
  request_reader_ = std::make_unique<dds::Reader<msg::TargetRequestPubSubType>>(
      *participant_, topic::ALLOC_TARGET_REQUEST,
      dds::ReaderChecks{msg::SCHEMA_VERSION, {msg::ROLE_TOOL, msg::ROLE_LAUNCHER}},
      [this](const msg::TargetRequest& m, const auto&) {
        const TargetRequestMessage r = wire::DecodeTargetRequest(m);
        const std::string from = m.header().sender().to_string();
        std::lock_guard<std::mutex> lock(mutex_);
        const auto refused = runs_.AddTargets(r.targets, Now());
        TargetReplyMessage reply{r.request_id, {}, {}};
        nlohmann::json refused_json = nlohmann::json::object();
        for (const auto& id : r.targets) {
          auto it = std::find_if(refused.begin(), refused.end(),
                                 [&](const auto& p) { return p.first == id; });
          if (it == refused.end()) {
            reply.accepted.push_back(id);
          } else {
            reply.refused.emplace_back(id, it->second);
            refused_json[id] = it->second;
          }
        }
        spdlog::info(
            "targets requested by {} ({}): accepted [{}]{}", from, r.request_id,
            fmt::join(reply.accepted, ","),
            refused.empty() ? std::string() : fmt::format("; refused {}", refused_json.dump()));
        target_requests_.push_back({{"request", r.request_id},
                                    {"from", from},
                                    {"at_s", Now()},
                                    {"accepted", reply.accepted},
                                    {"refused", refused_json}});
        unjournaled_.push_back({"target_requests", target_requests_.back()});
        replies_.push_back(wire::EncodeTargetReply(reply));
      });
  participant_->Enable();
}

AllocatorNode::~AllocatorNode() = default;

namespace {

msg::AssignmentSet ToMsg(const RunCoordinator::Allocation& a) {
  AssignmentSet set;
  set.round = a.round_id;
  set.epoch = a.epoch;
  set.mode = AllocationModeName(a.assignments.mode);
  // Queue positions count every item of a robot: a helper's clearing comes before the
  // pick it helps.
  std::map<std::string, std::uint32_t> next;
  for (const auto& s : a.assignments.assignments) {
    const auto from = a.target_epochs.find(s.target);
    const std::uint64_t epoch = from != a.target_epochs.end() ? from->second : a.epoch;
    for (const auto& [helper, objects] : s.helpers) {
      set.items.push_back({s.target, helper, next[helper]++, AssignmentItem::Kind::kClear,
                           objects, s.utility, epoch});
    }
    set.items.push_back({s.target, s.robot, next[s.robot]++, AssignmentItem::Kind::kPick,
                         s.counted, s.utility, epoch});
  }
  set.unallocatable = a.assignments.unallocatable;
  return wire::EncodeAssignment(set);
}

nlohmann::json ToJson(const RunCoordinator::Allocation& a) {
  nlohmann::json j = AssignmentsToJson(a.assignments);
  j["round"] = a.round_id;
  j["epoch"] = a.epoch;
  if (!a.target_epochs.empty()) j["target_epochs"] = a.target_epochs;
  return j;
}

}  // namespace

void AllocatorNode::Journalise() {
  if (!journal_) return;
  for (const auto& [key, entry] : unjournaled_)
    journal_->Append({{"kind", "report"}, {"key", key}, {"entry", entry}});
  unjournaled_.clear();
  nlohmann::json state = runs_.DurableState();
  std::string text = state.dump();
  if (text == journaled_state_) return;
  journal_->Append({{"kind", "state"}, {"state", std::move(state)}});
  journaled_state_ = std::move(text);
}

double AllocatorNode::Now() const {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0_).count();
}

msg::RunStatus AllocatorNode::RunStatusMessage() const {
  RunStatusReport s;
  s.phase = runs_.phase();
  s.success = runs_.success();
  s.summary = runs_.summary();
  s.round = runs_.round_id();
  s.allocation_epoch = runs_.epoch();
  for (const auto& id : runs_.LiveAgents()) s.live_agents.push_back(id);
  for (const auto& [t, p] : runs_.targets()) {
    if (p.status == TargetProgress::Status::kPicked) s.targets_done.push_back(t);
    if (p.status == TargetProgress::Status::kFailed) s.targets_failed.push_back(t);
  }
  return wire::EncodeRunStatus(s);
}

nlohmann::json AllocatorNode::Report() const {
  nlohmann::json r = ReportHeader(common_, started_at_);
  if (participant_) r["dds"] = DiscoveryReport(*participant_);
  std::lock_guard<std::mutex> lock(mutex_);
  nlohmann::json agents = nlohmann::json::object();
  for (const auto& [id, a] : runs_.agents()) {
    agents[id] = {{"epoch", a.epoch},
                  {"scene_complete", a.scene_complete},
                  {"scene_digest", a.scene_digest},
                  {"last_round", a.last_round}};
  }
  nlohmann::json targets = nlohmann::json::object();
  for (const auto& [t, p] : runs_.targets()) {
    targets[t] = TargetProgressToJson(p);
  }
  r["outcome"] = {{"phase", RunPhaseName(runs_.phase())},
                  {"success", runs_.success()},
                  {"summary", runs_.summary()},
                  {"round", runs_.round_id()},
                  {"targets", targets}};
  // Work cells: each one's own course of rounds.
  if (runs_.cells().size() > 1 || !runs_.cells().front().empty()) {
    nlohmann::json cells = nlohmann::json::object();
    for (const auto& name : runs_.cells()) {
      const RunCoordinator& c = runs_.cell(name);
      cells[name] = {{"robots", c.robots()},   {"phase", RunPhaseName(c.phase())},
                     {"round", c.round_id()},  {"epoch", c.epoch()},
                     {"success", c.success()}, {"summary", c.summary()}};
    }
    r["outcome"]["cells"] = cells;
  }
  r["received"] = {{"scene", scene_name_},
                   {"agents", agents},
                   {"strangers", runs_.strangers()},
                   {"samples",
                    {{topic::WORLD_SCENE, SampleCounts(*scene_reader_)},
                     {topic::AGENT_STATUS, SampleCounts(*agent_reader_)},
                     {topic::ALLOC_BID, SampleCounts(*bid_reader_)},
                     {topic::ALLOC_ACK, SampleCounts(*ack_reader_)},
                     {topic::TASK_PROGRESS, SampleCounts(*progress_reader_)},
                     {topic::ALLOC_TARGET_REQUEST, SampleCounts(*request_reader_)}}},
                   {"bids_refused", bids_refused_},
                   {"progress_refused", progress_refused_},
                   {"agents_found_hung", hung_agents_}};
  r["allocations_resent"] = runs_.resent();
  r["target_requests"] = target_requests_;
  r["announcements"] = announcements_;
  r["bids"] = bids_;
  r["allocations"] = allocations_;
  const auto& t = runs_.round_times();
  r["round_seconds"] = {{"round", runs_.round_id()},
                        {"bids", t.allocated >= 0 ? t.allocated - t.announced : -1.0},
                        {"acceptance", t.accepted >= 0 ? t.accepted - t.allocated : -1.0},
                        {"total", t.accepted >= 0 ? t.accepted - t.announced : -1.0}};
  return r;
}

int AllocatorNode::Run(StopSignal& stop) {
  using namespace std::chrono_literals;
  spdlog::info("waiting for the world and the agents on domain {}", common_.domain_id);
  std::uint64_t published_revision = ~0ull;
  auto last_publish = std::chrono::steady_clock::now();
  while (!stop.WaitFor(10ms)) {
    // An allocation is searched outside the lock, so that DDS callbacks never wait on it.
    std::optional<std::pair<std::uint64_t, AllocationProblem>> problem;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      problem = runs_.TakeProblem();
    }
    if (problem) {
      auto result = Allocate(problem->second, options_.coordinator.allocation);
      std::lock_guard<std::mutex> lock(mutex_);
      runs_.Install(problem->first, problem->second.robots, std::move(result), Now());
    }
    // Decide under the lock, write outside it: DDS callbacks take the same lock.
    std::vector<msg::TargetAnnouncement> announcements;
    std::optional<msg::AssignmentSet> assignment;
    std::optional<msg::RunStatus> status;
    std::vector<msg::TargetReply> replies;
    bool finished = false;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      replies.swap(replies_);
      if (options_.hang_timeout > 0) {
        for (const auto& robot : runs_.ExpireSilentAgents(Now(), options_.hang_timeout)) {
          spdlog::warn(
              "agent {} is hung: no status for {} s while its participant is alive; "
              "its targets go to the others",
              robot, options_.hang_timeout);
          ++hung_agents_;
        }
      }
      const auto announced = runs_.Tick(Now());
      const auto unacknowledged = runs_.TakeUnacknowledged();
      for (const auto& [robot, epoch] : unacknowledged) {
        spdlog::warn("agent {} has not acknowledged allocation {} within {} s: sent again", robot,
                     epoch, options_.coordinator.ack_timeout);
      }
      for (const Announcement& a : announced) {
        announcements.push_back(wire::EncodeAnnouncement(
            {a.round_id, a.targets, a.robots, options_.coordinator.bid_timeout, a.cell}));
        announcements_.push_back(
            {{"round", a.round_id}, {"targets", a.targets}, {"robots", a.robots}});
        if (!a.cell.empty()) announcements_.back()["cell"] = a.cell;
        unjournaled_.push_back({"announcements", announcements_.back()});
        trace_->Write("round", announcements_.back());
        spdlog::info("round {}: announced targets {} to {}", a.round_id, fmt::join(a.targets, ","),
                     fmt::join(a.robots, ","));
      }
      if (auto a = runs_.TakeAllocation()) {
        assignment = ToMsg(*a);
        // A resumed allocator hands out the allocation it had again: not a new one.
        const bool fresh = allocations_.empty() || allocations_.back()["epoch"] != a->epoch;
        if (fresh) {
          allocations_.push_back(ToJson(*a));
          unjournaled_.push_back({"allocations", allocations_.back()});
          trace_->Write("allocation", allocations_.back());
        }
        // Sent again for want of an acknowledgement: said above, not told again.
        if (fresh || unacknowledged.empty()) {
          std::vector<std::string> items;
          for (const auto& s : a->assignments.assignments)
            items.push_back(s.target + "->" + s.robot);
          spdlog::info("round {}: allocation {} ({}{}): {}{}", a->round_id, a->epoch,
                       AllocationModeName(a->assignments.mode),
                       a->assignments.proven
                           ? std::string()
                           : fmt::format(", not proven optimal: the search stopped at {} nodes",
                                         a->assignments.nodes),
                       fmt::join(items, ", "),
                       a->assignments.unallocatable.empty()
                           ? std::string()
                           : fmt::format("; unallocatable {}",
                                         fmt::join(a->assignments.unallocatable, ",")));
        }
      }
      const auto now = std::chrono::steady_clock::now();
      if (runs_.revision() != published_revision || now - last_publish > 1s) {
        status = RunStatusMessage();
        published_revision = runs_.revision();
        last_publish = now;
      }
      finished = runs_.phase() == RunPhase::kFinished;
      // Before anything goes out: what is announced or allocated is on disk first.
      Journalise();
    }
    for (auto& m : announcements) announce_writer_->Write(m);
    if (assignment) {
      {
        std::lock_guard<std::mutex> lock(mutex_);
        allocation_stamp_ns_ = dds::detail::NowNs();
      }
      assignment_writer_->Write(*assignment);
      std::lock_guard<std::mutex> lock(mutex_);
      runs_.MarkPublished(Now());
    }
    for (auto& r : replies) reply_writer_->Write(r);
    if (status) run_writer_->Write(*status);
    if (finished) break;
  }
  if (stop.stop_requested()) {
    WriteReport(common_.report_path, Report());
    return 128 + stop.signal_number();
  }
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (runs_.success()) {
      spdlog::info("run finished: {}", runs_.summary());
    } else {
      spdlog::error("run failed: {}", runs_.summary());
    }
  }
  // Stay until the others have read the end and left, so that none misses it.
  const auto deadline = std::chrono::steady_clock::now() +
                        std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                            std::chrono::duration<double>(options_.linger));
  run_writer_->WaitForAcknowledgments(std::chrono::duration<double>(options_.linger));
  while (run_writer_->matched() > 0 && std::chrono::steady_clock::now() < deadline &&
         !stop.WaitFor(50ms)) {
  }
  WriteReport(common_.report_path, Report());
  std::lock_guard<std::mutex> lock(mutex_);
  return runs_.success() ? kExitOk : kExitFailure;
}

}  // namespace mrtmp::allocator
