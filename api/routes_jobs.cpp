// Routes of processing jobs: queue, list, status, log, cancel.
#include "api/service.hpp"

#include "api/detail/resource_json.hpp"
#include "api/detail/route_helpers.hpp"
#include "db/catalog.hpp"
#include "db/job_queue.hpp"
#include "db/uploads.hpp"
#include "engine/formats/json_reader.hpp"

namespace strapgrav::api {

using nlohmann::json;
using namespace detail;

namespace {

/// Runs the engine's check of a job's config (when there is one).
void check_config(const ConfigValidator& validate, const json& cfg) {
  if (!validate) return;
  try {
    validate(cfg);
  } catch (const InputError& e) {
    // The config's field paths are relative to the config (unless they say "config").
    const std::string m = e.what();
    const bool named = m.rfind("config", 0) == 0;
    const std::string field = named || e.field().empty() ? e.field() : "config." + e.field();
    throw ApiError(400, "bad_request", named ? m : "config." + m, field);
  }
}

/// POST /v1/flights/{fid}/jobs: checks the body, the config, the calibration
/// and the flight's inputs, then queues the job.
Response queue_job(db::Pool& pool, const ServiceOptions& opt, const Validators& validators, Request& r) {
  auto c = pool.acquire();
  db::Flight f = flight_for(*c, r);
  json j = parse_body(r);
  JsonObject o(j, "");
  const json* config = o.raw("config");
  json cfg = config ? *config : json::object();
  if (!cfg.is_object()) o.fail("config", "expected an object");
  std::optional<std::int64_t> cal;
  if (const json* k = o.raw("calibration_id"); k && !k->is_null()) {
    if (!k->is_number_integer()) o.fail("calibration_id", "expected an integer or null");
    cal = k->get<std::int64_t>();
  }
  o.finish();
  check_config(validators.config, cfg);
  if (cal) {
    auto k = db::get_calibration(*c, *cal);
    if (!k || k->org != f.org)
      throw ApiError(400, "bad_request", "calibration_id: no calibration " + std::to_string(*cal),
                     "calibration_id");
  }
  for (const char* kind : {"imu", "gnss"})
    if (!db::find_upload(*c, f.id, kind, "complete"))
      throw ApiError(409, "missing_input",
                     std::string("flight ") + std::to_string(f.id) + " has no complete " + kind + " upload");
  db::JobSpec spec;
  spec.flight_id = f.id;
  spec.org = f.org;
  spec.config_json = cfg.dump();
  spec.calibration_id = cal;
  spec.max_attempts = opt.job_max_attempts;
  db::Transaction tx(*c);
  std::int64_t id = db::JobQueue::enqueue(*c, spec);
  tx.commit();
  return json_response(202, json{{"job_id", id}, {"state", to_string(db::JobState::Queued)}}.dump());
}

}  // namespace

void Service::add_job_routes() {
  db::Pool& pool = pool_;
  const ServiceOptions opt = opt_;
  const Validators validators = validators_;

  router_.add({"POST", "/v1/flights/{fid}/jobs", Access::Write, BodyKind::Json,
               "queue a processing job",
               [&pool, opt, validators](Request& r) { return queue_job(pool, opt, validators, r); },
               {}});
  router_.add({"GET", "/v1/flights/{fid}/jobs", Access::Read, BodyKind::None,
               "the jobs of a flight, newest first",
               [&pool](Request& r) {
                 auto c = pool.acquire();
                 db::Flight f = flight_for(*c, r);
                 db::Result ids = c->exec("SELECT id FROM jobs WHERE flight_id = $1 ORDER BY id DESC LIMIT 100",
                                          db::Params().int64(f.id));
                 db::JobQueue q(pool);
                 json arr = json::array();
                 for (int i = 0; i < ids.rows(); ++i)
                   if (auto s = q.status(ids.int64(i, 0))) arr.push_back(job_json(*s));
                 return ok({{"jobs", arr}});
               },
               {}});
  router_.add({"GET", "/v1/jobs/{jid}", Access::Read, BodyKind::None,
               "state and progress of a job",
               [this](Request& r) { return json_response(200, job_status_body(r)); },
               {}});
  router_.add({"GET", "/v1/jobs/{jid}/events", Access::Read, BodyKind::None, "the log of a job",
               [&pool](Request& r) {
                 db::JobQueue q(pool);
                 db::JobStatus s = job_for(q, r);
                 json arr = json::array();
                 for (const auto& e : q.events(s.id))
                   arr.push_back({{"at", e.at}, {"attempt", e.attempt}, {"kind", e.kind},
                                  {"message", e.message}});
                 return ok({{"job_id", s.id}, {"events", arr}});
               },
               {}});
  router_.add({"POST", "/v1/jobs/{jid}/cancel", Access::Write, BodyKind::None, "cancel a job",
               [&pool, this](Request& r) {
                 db::JobQueue q(pool);
                 db::JobStatus s = job_for(q, r);
                 // A finished job has nothing to stop: 409, not a 202 that
                 // promises a cancellation which never comes (issue 13).
                 auto finished = [&s](db::JobState st) {
                   return ApiError(409, "job_finished", "job " + std::to_string(s.id) + " is already " +
                                                            to_string(st) + ": nothing to cancel");
                 };
                 if (db::is_final(s.state)) throw finished(s.state);
                 auto state = q.cancel(s.id);
                 forget_job(s.id);
                 // It may have finished between the two reads.
                 if (state && (*state == db::JobState::Succeeded || *state == db::JobState::Failed))
                   throw finished(*state);
                 return json_response(202, json{{"job_id", s.id}, {"state", to_string(state ? *state : s.state)},
                                                {"cancel_requested", true}}.dump());
               },
               {}});
}

}  // namespace strapgrav::api
