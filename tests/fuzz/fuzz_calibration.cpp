/**
 * @file fuzz_calibration.cpp
 * @brief libFuzzer target: calibration documents (engine/calibration/calibration.hpp),
 *        as `POST /v1/calibrations` stores them and `process --calibration`
 *        reads them: format and version, the method and its payload (BSC,
 *        BSSC, thermal models, look-up tables with their grids).
 *        Accepted documents must round-trip (fuzz_documents.hpp).
 */
#include <cstddef>
#include <cstdint>

#include "engine/calibration/calibration.hpp"
#include "fuzz_documents.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace strapgrav;
  (void)fuzz::check_document<CalibrationDocument>(fuzz::fuzz_bytes(data, size), "calibration",
                                                  [](const nlohmann::json& j) { return calibration_from_json(j); });
  return 0;
}
