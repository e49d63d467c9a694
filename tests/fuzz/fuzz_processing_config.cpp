/**
 * @file fuzz_processing_config.cpp
 * @brief libFuzzer target: processing configs (engine/processing/processing_config.hpp),
 *        the JSON a job carries (`POST /v1/flights/{fid}/jobs`) and
 *        `strapgrav process --config` reads: strict JSON, every field's
 *        type and range, the GNSS column map, reference stations, lines.
 *        Accepted configs must round-trip (fuzz_documents.hpp).
 */
#include <cstddef>
#include <cstdint>

#include "engine/processing/processing_config.hpp"
#include "fuzz_documents.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace strapgrav;
  (void)fuzz::check_document<ProcessingConfig>(fuzz::fuzz_bytes(data, size), "config",
                                               [](const nlohmann::json& j) { return processing_config_from_json(j); });
  return 0;
}
