/**
 * @file connection_options.hpp
 * @brief The libpq parameters every connection opens with: the caller's
 *        conninfo (key=value or postgresql:// URL) plus TCP time-outs where
 *        the caller set none, so that a network that stops answering (a cut
 *        link, a host gone: no RST, no FIN) fails a statement in seconds
 *        instead of leaving a thread blocked in libpq for the ~15 minutes of
 *        the kernel's retransmissions (issue 13, fault injection).
 *
 * The keywords are libpq's (PostgreSQL 15 documentation, libpq §34.1.2
 * "Parameter Key Words"): `connect_timeout` (seconds to wait for a
 * connection), `keepalives`, `keepalives_idle` (seconds of inactivity
 * before a keepalive probe), `keepalives_interval` (seconds between
 * unanswered probes), `keepalives_count` (probes lost before the
 * connection is dead) and `tcp_user_timeout` ("the number of milliseconds
 * that transmitted data may remain unacknowledged before a connection is
 * forcibly closed"). libpq ignores all but connect_timeout on Unix-domain
 * sockets, so the embedded cluster is unaffected.
 */
#pragma once

#include <string>
#include <vector>

namespace strapgrav::db {

/// One libpq connection keyword and its value.
struct ConnParam {
  std::string keyword;  ///< libpq keyword (e.g. "host")
  std::string value;    ///< its value
};

/// Seconds a connection attempt may take (a SYN into a cut link is never answered).
inline constexpr int kConnectTimeout_s = 10;
/// Seconds of silence on a connection before TCP sends a keepalive probe.
inline constexpr int kKeepalivesIdle_s = 5;
/// Seconds between unanswered keepalive probes.
inline constexpr int kKeepalivesInterval_s = 2;
/// Unanswered probes after which the connection is dead (idle 5 s + 3 × 2 s: 11 s).
inline constexpr int kKeepalivesCount = 3;
/**
 * Milliseconds sent data may stay unacknowledged before the kernel closes
 * the connection (TCP_USER_TIMEOUT, which also bounds the keepalive probes
 * on Linux): a statement sent into a cut link fails after 10 s. Well below
 * the workers' default lease (60 s), so the lease keeper sees its heartbeat
 * fail, and gives up the job, before another worker may take it over.
 */
inline constexpr int kTcpUserTimeout_ms = 10000;

/**
 * @brief The parameters of `conninfo` (every keyword it sets, as libpq's
 *        PQconninfoParse reads it) followed by the time-outs above for the
 *        keywords it does not set; the caller's values always win.
 * @return empty when libpq cannot parse `conninfo` (the caller then
 *         connects with the string as it is, and libpq reports why).
 */
std::vector<ConnParam> with_network_timeouts(const std::string& conninfo);

}  // namespace strapgrav::db
