#include "db/job_state.hpp"

#include <ostream>

namespace strapgrav::db {

std::string to_string(JobState s) {
  switch (s) {
    case JobState::Queued: return "queued";
    case JobState::Running: return "running";
    case JobState::Succeeded: return "succeeded";
    case JobState::Failed: return "failed";
    case JobState::Cancelled: return "cancelled";
  }
  return "queued";
}

std::optional<JobState> parse_job_state(std::string_view name) {
  for (JobState s : {JobState::Queued, JobState::Running, JobState::Succeeded, JobState::Failed,
                     JobState::Cancelled})
    if (name == to_string(s)) return s;
  return std::nullopt;
}

bool is_final(JobState s) noexcept {
  return s == JobState::Succeeded || s == JobState::Failed || s == JobState::Cancelled;
}

std::ostream& operator<<(std::ostream& out, JobState s) { return out << to_string(s); }

}  // namespace strapgrav::db
