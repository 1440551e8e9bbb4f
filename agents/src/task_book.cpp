#include "mrtmp/agents/task_book.h"

#include <algorithm>

#include <fmt/format.h>

namespace mrtmp::agents {

std::string TaskBook::Key(const AllocatedTask& t) {
  return t.task.kind == Task::Kind::kPick ? "pick/" + t.task.target
                                          : fmt::format("clear/{}/{}", t.epoch, t.task.target);
}

void TaskBook::Assign(std::vector<AllocatedTask> tasks) {
  tasks_ = std::move(tasks);
  for (const auto& t : tasks_) {
    const auto f = failed_.find(Key(t));
    if (f == failed_.end() || t.epoch <= f->second) continue;
    finished_.erase(f->first);
    failed_.erase(f);
  }
}

const AllocatedTask* TaskBook::Next() const {
  for (const auto& t : tasks_) {
    if (!finished_.count(Key(t))) return &t;
  }
  return nullptr;
}

void TaskBook::Finish(const AllocatedTask& t, bool success) {
  const std::string key = Key(t);
  finished_.insert(key);
  if (success) {
    failed_.erase(key);
    return;
  }
  // A newer allocation that still held the task while it ran was made before the failure
  // was known: only one newer than that answers it.
  std::uint64_t epoch = t.epoch;
  for (const auto& a : tasks_) {
    if (Key(a) == key) epoch = std::max(epoch, a.epoch);
  }
  failed_[key] = epoch;
}

bool TaskBook::Holds(const Task& t) const {
  return std::any_of(tasks_.begin(), tasks_.end(), [&](const AllocatedTask& a) {
    return a.task.kind == t.kind && a.task.target == t.target;
  });
}

void TaskBook::ForgetEpochs() {
  for (auto& [key, epoch] : failed_) epoch = 0;
}

}  // namespace mrtmp::agents
