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
  } else {
    failed_[key] = t.epoch;
  }
}

bool TaskBook::Holds(const Task& t) const {
  return std::any_of(tasks_.begin(), tasks_.end(), [&](const AllocatedTask& a) {
    return a.task.kind == t.kind && a.task.target == t.target;
  });
}

void TaskBook::ForgetEpochs() {
  for (auto& [key, epoch] : failed_) epoch = 0;
  for (auto it = finished_.begin(); it != finished_.end();) {
    it = it->rfind("clear/", 0) == 0 ? finished_.erase(it) : std::next(it);
  }
  for (auto it = failed_.begin(); it != failed_.end();) {
    it = it->first.rfind("clear/", 0) == 0 ? failed_.erase(it) : std::next(it);
  }
}

}  // namespace mrtmp::agents
