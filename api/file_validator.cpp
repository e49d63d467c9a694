#include "api/file_validator.hpp"

#include <string>

#include "engine/core/error.hpp"
#include "engine/formats/gnss_columns.hpp"
#include "engine/formats/json_reader.hpp"
#include "engine/formats/series_check.hpp"

namespace strapgrav::api {

FileValidator engine_file_validator() {
  return [](std::istream& in, const UploadedFile& file) {
    if (file.kind == "imu") {
      (void)check_imu_stream(in, file.name);
    } else if (file.kind == "gnss") {
      // The flight's layout was checked when the flight was made.
      JsonObject format(file.gnss_format, "flight gnss");
      (void)check_gnss_stream(in, file.name, {}, gnss_csv_layout_from_json(format));
    } else {
      throw InputError(file.name + ": no reader for files of kind '" + file.kind + "'");
    }
  };
}

}  // namespace strapgrav::api
