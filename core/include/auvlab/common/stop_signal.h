#pragma once
// SIGTERM and SIGINT as a request to stop at the next safe point, so that a job that is told to stop
// (Ctrl-C, `kill`, Slurm's --signal before a time limit or a preemption) leaves a run directory that
// --resume continues exactly: `auvlab train` finishes its episode and writes a checkpoint, `auvlab run`
// finishes its episode (its rows are already on disk). Further stop signals change nothing (a stage
// often gets one from its parent and one from the terminal or Slurm); SIGKILL or SIGQUIT stop at once,
// and the run directory is crash-safe for that too.
//
// Thread safety: the flag is a sig_atomic_t written only by the handler; read it from any thread.

namespace auvlab {

/// Installs the handlers for SIGTERM and SIGINT.
void installStopSignalHandlers();

/// True once a stop signal arrived.
bool stopRequested();

/// The signal that asked to stop (0 when none): a forwarding parent passes the same one on.
int stopSignal();

}  // namespace auvlab
