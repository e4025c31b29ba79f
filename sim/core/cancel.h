// A process-wide request to stop every running simulation: set from a signal handler (the
// command line's SIGINT) or from Python's KeyboardInterrupt, checked by the integrator
// between steps (one relaxed atomic load per step). A run that sees it ends as failed with
// the message "cancelled at t = … s"; the callers then write nothing (sepsim run, studies)
// or raise (Python). Studies stop at their next simulation step, whichever thread runs it.
#pragma once

namespace sepsim::sim {

/// Ask every running and later simulation to stop (async-signal-safe).
void RequestCancel();
/// Clear the request (before new work).
void ClearCancel();
/// True while a request stands.
bool CancelRequested();

}  // namespace sepsim::sim
