#pragma once

// Fault injection into the agent process (the fault suite's hangs): SIGUSR1 makes the
// whole agent hang, WorkerHangSignal() only its worker thread, SIGUSR2 lets it go on.

#include <signal.h>

#include "mrtmp/common/process.h"

namespace mrtmp::agents {

/// This signal (SIGRTMIN + 1) hangs the agent's worker thread only, while its
/// coordination loop goes on; SIGUSR2 lets it go on. SIGUSR1 hangs both.
inline int WorkerHangSignal() { return SIGRTMIN + 1; }

/// Installs the handlers of SIGUSR1, SIGUSR2 and WorkerHangSignal().
void InstallHangSignals();
/// Whether a hang is requested for the calling thread (`worker`: the worker thread).
bool HangRequested(bool worker);
/// While a hang is requested, the calling thread makes no progress; DDS's own threads go
/// on, so the process stays alive to its peers: what a deadlocked planner looks like from
/// outside. `what` names the thread in the log. Returns true when it waited.
bool WaitWhileHung(const StopSignal& stop, const char* what, bool worker);

}  // namespace mrtmp::agents
