#include "api/engine_validators.hpp"

#include "api/file_validator.hpp"
#include "engine/calibration/calibration.hpp"
#include "engine/core/error.hpp"
#include "engine/processing/processing_config.hpp"

namespace strapgrav::api {

Validators engine_validators() {
  Validators v;
  v.config = [](const nlohmann::json& config) {
    if (config.is_object() && config.contains("lines") && config["lines"].is_object() &&
        config["lines"].contains("plan"))
      throw InputError("lines.plan",
                       "not accepted by the service: a job's config may not name a file on the server "
                       "(the command line's `process --config` reads a plan beside its config)");
    (void)processing_config_from_json(config);
  };
  v.file = engine_file_validator();
  v.calibration = [](const nlohmann::json& document) { (void)calibration_from_json(document); };
  return v;
}

}  // namespace strapgrav::api
