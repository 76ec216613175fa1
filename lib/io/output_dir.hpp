#pragma once
// Checks on a run's output directory, done before any work so that a long run cannot fail at
// the end for want of a writable place to put its results.
#include <filesystem>
#include <string>
#include <vector>

namespace rpbc::io {

// Creates `dir` (and its parents) if needed, locks it (lock_output_dir) and checks that it is a
// writable directory. If any of `files_we_write` (names relative to `dir`) already exists
// there, refuses unless `force`. Refuses, even with `force`, a directory that holds another
// command's results (a campaign's samples.csv for `command` "simulate", an interrupted
// campaign's partial log for "merge", …). Throws rpbc::UserError naming `dir`. Once accepted,
// removes the temporary files a killed run left there (remove_stale_temporaries).
void prepare_output_dir(const std::filesystem::path& dir, bool force,
                        const std::vector<std::string>& files_we_write, const std::string& command);

// Takes an exclusive advisory lock (flock) on the existing directory `dir` for the rest of the
// process, so that two runs never write the same results; a second call for the same
// directory is a no-op. Throws rpbc::UserError if another process holds it.
void lock_output_dir(const std::filesystem::path& dir);

// For a directory that is only read (a shard being merged): a shared lock, held until the
// process exits. Throws rpbc::UserError if a run holds its exclusive lock (it is still being
// written); two readers do not exclude each other. An unreadable directory is let through.
void hold_read_lock(const std::filesystem::path& dir);

}  // namespace rpbc::io
