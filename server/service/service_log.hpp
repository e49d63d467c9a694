/**
 * @file service_log.hpp
 * @brief One-line, timestamped, thread-safe log messages of the service on stderr.
 */
#pragma once

#include <string>

namespace strapgrav::server {

/// Writes "2026-01-01T12:00:00.123Z LEVEL message" to stderr (one write per line).
void log_line(const char* level, const std::string& message);

/// Silences info messages (errors still print).
void set_log_quiet(bool quiet);

}  // namespace strapgrav::server
