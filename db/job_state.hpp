/**
 * @file job_state.hpp
 * @brief The state of a job in the queue. The `jobs.state` column and the
 *        API's `"state"` hold its name (queued, running, succeeded, failed,
 *        cancelled); the code compares the enum, and converts only where a
 *        name is read or written (the db layer, the JSON of the API).
 */
#pragma once

#include <iosfwd>
#include <optional>
#include <string>
#include <string_view>

namespace strapgrav::db {

/// Where a job is in its life (DESIGN.md: queued → running → succeeded | failed | cancelled).
enum class JobState {
  Queued,     ///< waiting to be claimed (new, retried after a failure, or handed back)
  Running,    ///< claimed by a worker that holds its lease
  Succeeded,  ///< results stored
  Failed,     ///< failed permanently, or more often than its max_attempts
  Cancelled,  ///< cancelled by a user
};

/// "queued" | "running" | "succeeded" | "failed" | "cancelled".
std::string to_string(JobState s);
/// Parses a state name; std::nullopt when unknown.
std::optional<JobState> parse_job_state(std::string_view name);
/// True for the states a job never leaves: succeeded, failed, cancelled.
[[nodiscard]] bool is_final(JobState s) noexcept;
/// Writes the state's name (logs, test failure messages).
std::ostream& operator<<(std::ostream& out, JobState s);

}  // namespace strapgrav::db
