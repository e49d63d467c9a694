// Routes of the raw-file uploads of a flight (PUT streams into an
// UploadSink, see api/upload_sink.hpp; GET gives the state and resume offset).
#include "api/service.hpp"

#include "api/detail/resource_json.hpp"
#include "api/detail/route_helpers.hpp"
#include "api/upload_sink.hpp"

namespace strapgrav::api {

using nlohmann::json;
using namespace detail;

void Service::add_upload_routes() {
  db::Pool& pool = pool_;
  const ServiceOptions opt = opt_;
  const Validators validators = validators_;

  for (const std::string kind : {"imu", "gnss"}) {
    router_.add({"PUT", "/v1/flights/{fid}/" + kind, Access::Write, BodyKind::Stream,
                 "upload (or resume uploading) the raw " + kind + " file",
                 {},
                 [&pool, opt, validators, kind](Request& r) -> std::unique_ptr<UploadSink> {
                   db::Flight flight;
                   {
                     auto c = pool.acquire();
                     flight = flight_for(*c, r);
                   }
                   return open_upload_sink(pool, flight.id, kind, r, opt.max_upload_bytes,
                                           validators.file, json::parse(flight.gnss_format_json));
                 }});
    router_.add({"GET", "/v1/flights/{fid}/" + kind, Access::Read, BodyKind::None,
                 "state of the " + kind + " upload (size, SHA-256, resume offset)",
                 [&pool, kind](Request& r) {
                   auto c = pool.acquire();
                   db::Flight f = flight_for(*c, r);
                   return ok(upload_status(*c, f.id, kind));
                 },
                 {}});
  }
}

}  // namespace strapgrav::api
