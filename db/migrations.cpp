#include "db/migrations.hpp"

namespace strapgrav::db {

namespace {

// Advisory lock key for migrations ("strapgrv" as ASCII bytes).
constexpr const char* kLockKey = "7310593858149495414";

const char* const kV1 = R"SQL(
CREATE TABLE tokens (
  id          bigserial PRIMARY KEY,
  hash        bytea NOT NULL UNIQUE,
  role        text NOT NULL CHECK (role IN ('crew', 'viewer', 'admin')),
  org         text NOT NULL,
  label       text NOT NULL DEFAULT '',
  created_at  timestamptz NOT NULL DEFAULT now(),
  revoked_at  timestamptz
);

CREATE TABLE campaigns (
  id           bigserial PRIMARY KEY,
  org          text NOT NULL,
  name         text NOT NULL,
  imu_model    text NOT NULL,
  imu_serial   text NOT NULL,
  lever_arm_m  double precision[] NOT NULL,
  created_at   timestamptz NOT NULL DEFAULT now()
);
CREATE INDEX campaigns_org ON campaigns (org, id);

CREATE TABLE flights (
  id           bigserial PRIMARY KEY,
  campaign_id  bigint NOT NULL REFERENCES campaigns (id) ON DELETE CASCADE,
  name         text NOT NULL,
  flight_date  date NOT NULL,
  reference    jsonb NOT NULL,
  created_at   timestamptz NOT NULL DEFAULT now()
);
CREATE INDEX flights_campaign ON flights (campaign_id, id);

-- A raw file, stored as chunks so that it never has to be held whole and
-- so that an interrupted upload resumes at received_bytes.
CREATE TABLE uploads (
  id              bigserial PRIMARY KEY,
  flight_id       bigint NOT NULL REFERENCES flights (id) ON DELETE CASCADE,
  kind            text NOT NULL CHECK (kind IN ('imu', 'gnss')),
  state           text NOT NULL CHECK (state IN ('partial', 'complete')),
  total_bytes     bigint NOT NULL CHECK (total_bytes >= 0),
  received_bytes  bigint NOT NULL DEFAULT 0,
  sha256          text,
  created_at      timestamptz NOT NULL DEFAULT now(),
  updated_at      timestamptz NOT NULL DEFAULT now(),
  completed_at    timestamptz
);
CREATE UNIQUE INDEX uploads_one_partial ON uploads (flight_id, kind) WHERE state = 'partial';
CREATE UNIQUE INDEX uploads_one_complete ON uploads (flight_id, kind) WHERE state = 'complete';

CREATE TABLE upload_chunks (
  upload_id     bigint NOT NULL REFERENCES uploads (id) ON DELETE CASCADE,
  seq           integer NOT NULL,
  offset_bytes  bigint NOT NULL,
  size          integer NOT NULL,
  sha256        bytea NOT NULL,
  data          bytea NOT NULL,
  PRIMARY KEY (upload_id, seq)
);
-- Raw instrument data: store out of line without trying to compress.
ALTER TABLE upload_chunks ALTER COLUMN data SET STORAGE EXTERNAL;

CREATE TABLE calibrations (
  id          bigserial PRIMARY KEY,
  org         text NOT NULL,
  method      text NOT NULL,
  imu_serial  text NOT NULL,
  document    jsonb NOT NULL,
  created_at  timestamptz NOT NULL DEFAULT now()
);

CREATE TABLE jobs (
  id                bigserial PRIMARY KEY,
  flight_id         bigint REFERENCES flights (id) ON DELETE CASCADE,
  org               text NOT NULL,
  kind              text NOT NULL DEFAULT 'process',
  config            jsonb NOT NULL DEFAULT '{}',
  calibration_id    bigint REFERENCES calibrations (id),
  state             text NOT NULL DEFAULT 'queued'
                    CHECK (state IN ('queued', 'running', 'succeeded', 'failed', 'cancelled')),
  attempt           integer NOT NULL DEFAULT 0,   -- claims so far: the fencing token
  failures          integer NOT NULL DEFAULT 0,   -- failed or abandoned attempts
  max_attempts      integer NOT NULL DEFAULT 3,
  run_after         timestamptz NOT NULL DEFAULT now(),
  lease_owner       text,
  lease_expires     timestamptz,
  cancel_requested  boolean NOT NULL DEFAULT false,
  progress          double precision NOT NULL DEFAULT 0,
  stage             text NOT NULL DEFAULT '',
  error             text,
  created_at        timestamptz NOT NULL DEFAULT now(),
  started_at        timestamptz,
  finished_at       timestamptz,
  updated_at        timestamptz NOT NULL DEFAULT now()
);
CREATE INDEX jobs_ready ON jobs (run_after, id) WHERE state = 'queued';
CREATE INDEX jobs_leases ON jobs (lease_expires) WHERE state = 'running';
CREATE INDEX jobs_flight ON jobs (flight_id, id);

CREATE TABLE job_events (
  id       bigserial PRIMARY KEY,
  job_id   bigint NOT NULL REFERENCES jobs (id) ON DELETE CASCADE,
  at       timestamptz NOT NULL DEFAULT now(),
  attempt  integer NOT NULL,
  kind     text NOT NULL,
  message  text NOT NULL DEFAULT ''
);
CREATE INDEX job_events_job ON job_events (job_id, id);

-- One result set per successful job, written in the same transaction as
-- the fenced state change.
CREATE TABLE result_sets (
  job_id      bigint PRIMARY KEY REFERENCES jobs (id) ON DELETE CASCADE,
  flight_id   bigint NOT NULL REFERENCES flights (id) ON DELETE CASCADE,
  report      text NOT NULL DEFAULT '',
  created_at  timestamptz NOT NULL DEFAULT now()
);
CREATE INDEX result_sets_flight ON result_sets (flight_id, job_id);

CREATE TABLE gravity_rows (
  job_id     bigint NOT NULL REFERENCES result_sets (job_id) ON DELETE CASCADE,
  idx        integer NOT NULL,
  time_s     double precision NOT NULL,
  lat_deg    double precision,
  lon_deg    double precision,
  h_m        double precision,
  line       text,
  dgn_mgal   double precision,
  dge_mgal   double precision,
  dgd_mgal   double precision,
  sdgn_mgal  double precision,
  sdge_mgal  double precision,
  sdgd_mgal  double precision,
  PRIMARY KEY (job_id, idx)
);

CREATE TABLE closures (
  job_id    bigint PRIMARY KEY REFERENCES result_sets (job_id) ON DELETE CASCADE,
  document  jsonb NOT NULL
);

CREATE TABLE lines (
  job_id    bigint PRIMARY KEY REFERENCES result_sets (job_id) ON DELETE CASCADE,
  document  jsonb NOT NULL
);
)SQL";

// A replaced complete upload is marked superseded in the transaction that
// completes its successor, and its chunks are deleted afterwards, off the
// request path (deleting hundreds of MB of chunks takes seconds).
const char* kV2 = R"SQL(
ALTER TABLE uploads DROP CONSTRAINT uploads_state_check;
ALTER TABLE uploads ADD CONSTRAINT uploads_state_check
  CHECK (state IN ('partial', 'complete', 'superseded'));
CREATE INDEX uploads_superseded ON uploads (flight_id, kind) WHERE state = 'superseded';
)SQL";

// A flight may say how its GNSS CSV export names its columns (the upload is
// validated, and its jobs read it, with that layout); a result set keeps
// the product's metadata (product.json; none for older result sets).
const char* kV3 = R"SQL(
ALTER TABLE flights ADD COLUMN gnss_format jsonb NOT NULL DEFAULT '{}'::jsonb;
ALTER TABLE result_sets ADD COLUMN product jsonb;
)SQL";

// A result set keeps the flight's quality report (report.html of
// `strapgrav process --report`; none for older result sets).
const char* kV4 = R"SQL(
ALTER TABLE result_sets ADD COLUMN report_html text;
)SQL";

}  // namespace

const std::vector<Migration>& migrations() {
  static const std::vector<Migration> all = {
      {1, "campaigns, flights, chunked uploads, jobs, results, tokens", kV1},
      {2, "superseded uploads, deleted after the replacing upload completes", kV2},
      {3, "the GNSS CSV layout of a flight, the product metadata of a result set", kV3},
      {4, "the quality report (report.html) of a result set", kV4},
  };
  return all;
}

int schema_version(Connection& c) {
  Result exists = c.exec("SELECT to_regclass('schema_migrations') IS NOT NULL");
  if (!exists.boolean(0, 0)) return 0;
  Result r = c.exec("SELECT coalesce(max(version), 0) FROM schema_migrations");
  return static_cast<int>(r.int64(0, 0));
}

int migrate(Connection& c) {
  Transaction tx(c);
  c.exec(std::string("SELECT pg_advisory_xact_lock(") + kLockKey + ")");
  c.exec(
      "CREATE TABLE IF NOT EXISTS schema_migrations ("
      " version integer PRIMARY KEY, name text NOT NULL,"
      " applied_at timestamptz NOT NULL DEFAULT now())");
  int have = schema_version(c);
  const auto& all = migrations();
  int newest = all.empty() ? 0 : all.back().version;
  if (have > newest)
    throw DbError("database: schema version " + std::to_string(have) +
                  " is newer than this build knows (" + std::to_string(newest) +
                  "); upgrade strapgrav");
  int applied = 0;
  for (const Migration& m : all) {
    if (m.version <= have) continue;
    try {
      c.exec(m.sql);
    } catch (const DbError& e) {
      throw DbError("migration " + std::to_string(m.version) + " (" + m.name +
                        ") failed: " + e.what(),
                    e.sqlstate());
    }
    c.exec("INSERT INTO schema_migrations (version, name) VALUES ($1, $2)",
           Params().int64(m.version).text(m.name));
    ++applied;
  }
  tx.commit();
  return applied;
}

}  // namespace strapgrav::db
