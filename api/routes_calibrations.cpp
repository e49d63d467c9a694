// Routes of calibration documents.
#include "api/service.hpp"

#include "api/detail/route_helpers.hpp"
#include "db/catalog.hpp"
#include "engine/formats/json_reader.hpp"

namespace strapgrav::api {

using nlohmann::json;
using namespace detail;

void Service::add_calibration_routes() {
  db::Pool& pool = pool_;
  const Validators validators = validators_;

  router_.add({"POST", "/v1/calibrations", Access::Write, BodyKind::Json,
               "store a calibration document",
               [&pool, validators](Request& r) {
                 json j = parse_body(r);
                 JsonObject o(j, "");
                 db::Calibration k;
                 k.org = r.principal.org;
                 k.method = o.string_or("method", "", {"bsc", "bssc", "thermal", "lut"});
                 if (k.method.empty()) o.fail("method", "missing required field");
                 k.imu_serial = limited_name("imu_serial", o.string("imu_serial"));
                 const json* doc = o.raw("document");
                 if (!doc) o.fail("document", "missing required field");
                 if (!doc->is_object()) o.fail("document", "expected an object");
                 o.finish();
                 if (validators.calibration) {
                   try {
                     validators.calibration(*doc);
                   } catch (const InputError& e) {
                     // The document's field paths are relative to the document.
                     throw ApiError(400, "bad_request", std::string("document.") + e.what(),
                                    e.field().empty() ? std::string() : "document." + e.field());
                   }
                 }
                 k.document_json = doc->dump();
                 auto c = pool.acquire();
                 return created({{"id", db::create_calibration(*c, k)}});
               },
               {}});
  router_.add({"GET", "/v1/calibrations/{kid}", Access::Read, BodyKind::None,
               "a calibration document",
               [&pool](Request& r) {
                 auto c = pool.acquire();
                 std::int64_t id = id_param(r, "kid", "calibration");
                 auto k = db::get_calibration(*c, id);
                 if (!k || !visible(r.principal, k->org))
                   throw ApiError(404, "not_found", "no calibration " + std::to_string(id));
                 return ok({{"id", k->id},
                            {"method", k->method},
                            {"imu_serial", k->imu_serial},
                            {"document", json::parse(k->document_json)},
                            {"created_at", k->created_at}});
               },
               {}});
}

}  // namespace strapgrav::api
