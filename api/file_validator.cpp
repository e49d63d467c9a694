#include "api/file_validator.hpp"

#include <string>

#include "engine/core/error.hpp"
#include "engine/formats/series_check.hpp"

namespace strapgrav::api {

FileValidator engine_file_validator() {
  return [](std::istream& in, const std::string& kind, const std::string& name) {
    if (kind == "imu")
      (void)check_imu_stream(in, name);
    else if (kind == "gnss")
      (void)check_gnss_stream(in, name);
    else
      throw InputError(name + ": no reader for files of kind '" + kind + "'");
  };
}

}  // namespace strapgrav::api
