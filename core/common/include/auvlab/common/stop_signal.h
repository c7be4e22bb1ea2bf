#pragma once
// SIGTERM, SIGINT and SIGHUP as a request to stop at the next safe point, so that a job that is told to
// stop (Ctrl-C, `kill`, a closed terminal, Slurm's --signal before a time limit or a preemption) leaves
// a run directory that --resume continues exactly: `auvlab train` finishes its episode and writes a
// checkpoint, `auvlab run` finishes its episode (its rows are already on disk). Further stop signals
// change nothing (a stage often gets one from its parent and one from the terminal or Slurm); SIGKILL
// or SIGQUIT stop at once, and the run directory is crash-safe for that too. A SIGHUP ignored at the
// start (`nohup`) stays ignored. A process started with process.h's spawnLogged (a cell, a stage) is
// told to stop (SIGTERM) when its parent ends in any way, so none outlives a parent killed outright.
//
// The signals are taken by a thread of their own and blocked in the installing thread and in every
// thread started after it, so no handler ever runs on a thread that computes: Debian 12's oneDNN
// 2.6 JIT GEMM kernels point the stack pointer into a heap buffer while they run, and a signal
// handled there writes its frame into the heap (oneDNN issue #4845, fixed in 3.11; under a stream of
// signals 10 of 10 `auvlab train` runs of DHEA-MECD aborted with "corrupted size vs. prev_size").
// `auvlab` routes the signals to that thread first thing, before any library starts a thread; until a
// job installs the stop handling they keep their default action (the process ends). Processes
// started with process.h's functions begin with nothing blocked.
//
// Thread safety: the flag is an atomic set by the signal thread (or a handler); read it from any thread.

namespace auvlab {

/// The environment variable in which spawnLogged names the parent's pid to the child; the child's
/// installStopSignalHandlers() then asks the kernel for a SIGTERM when that parent ends.
inline constexpr const char* kStopWithParentVariable = "AUVLAB_STOP_WITH_PARENT";

/// Blocks SIGTERM, SIGINT and SIGHUP in this thread (and so in every thread it starts later) and has a thread
/// of their own take them; their action stays the default one (idempotent).
void takeStopSignalsOnOwnThread();

/// Takes SIGTERM, SIGINT and SIGHUP as stop requests from now on (idempotent; routes them first if not
/// yet); in a process spawnLogged started, the parent's end as well.
void installStopSignalHandlers();

/// True once a stop signal arrived.
bool stopRequested();

/// The signal that asked to stop (0 when none): a forwarding parent passes the same one on.
int stopSignal();

}  // namespace auvlab
