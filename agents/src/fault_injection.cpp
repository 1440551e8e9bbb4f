#include "fault_injection.h"

#include <signal.h>

#include <atomic>
#include <chrono>

#include <spdlog/spdlog.h>

namespace mrtmp::agents {

namespace {

enum HangRequest : int { kHangNone, kHangProcess, kHangWorker };
std::atomic<int> hang_requested{kHangNone};
static_assert(std::atomic<int>::is_always_lock_free, "set from a signal handler");
int worker_hang_signal = 0;  // set before the handler is installed

extern "C" void OnHangSignal(int signal_number) {
  hang_requested = signal_number == SIGUSR1   ? kHangProcess
                   : signal_number == SIGUSR2 ? kHangNone
                                              : kHangWorker;
}

}  // namespace

void InstallHangSignals() {
  worker_hang_signal = WorkerHangSignal();
  struct sigaction action {};
  action.sa_handler = OnHangSignal;
  sigemptyset(&action.sa_mask);
  action.sa_flags = SA_RESTART;
  for (int s : {SIGUSR1, SIGUSR2, worker_hang_signal}) ::sigaction(s, &action, nullptr);
}

bool HangRequested(bool worker) {
  const int h = hang_requested;
  return h == kHangProcess || (worker && h == kHangWorker);
}

bool WaitWhileHung(const StopSignal& stop, const char* what, bool worker) {
  if (!HangRequested(worker)) return false;
  spdlog::warn("hanging on request: the {} stops until SIGUSR2", what);
  while (HangRequested(worker) && !stop.WaitFor(std::chrono::milliseconds(20))) {
  }
  spdlog::warn("the {} goes on (SIGUSR2)", what);
  return true;
}

}  // namespace mrtmp::agents
