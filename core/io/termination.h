// What a termination signal (SIGTERM, SIGINT) does to a g2p process: it lets an atomic move into
// place that has begun finish, removes the files that only this process could have completed (the
// temporaries it is writing) or that only it holds (its lock files), says so on stderr, and ends
// with status 128 + the signal, as a shell reports a process a signal ended. What is kept in
// resumable form — a training's checkpoints, a demos or feature cache's partial files, a store's
// finished stages — resumes on the next run; nothing finished is touched.
#pragma once

#include <mutex>
#include <string>

namespace g2p {

// Once, at the start of main: SIGTERM and SIGINT are handled as above, the message naming
// `program` (e.g. "g2p train"). Without it (a library user, a test) signals keep their defaults.
void HandleTerminationSignals(const std::string& program);

// Files removed if the process is stopped by a signal before it says otherwise (Forget).
void RemoveOnTermination(const std::string& path);
void ForgetOnTermination(const std::string& path);

// Held while a finished temporary is moved into place: a signal waits for the rename, so the
// target is either the old file or the new one and the temporary is gone either way.
std::unique_lock<std::mutex> HoldOffTermination();

// Removes every registered file now (a handler of its own, the registry's per-stage one, calls it
// before it ends the process); returns how many it removed.
int RemoveRegisteredFiles();

}  // namespace g2p
