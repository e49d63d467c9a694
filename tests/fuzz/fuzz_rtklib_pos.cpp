/**
 * @file fuzz_rtklib_pos.cpp
 * @brief libFuzzer target: RTKLIB .pos files (engine/formats/rtklib_pos.hpp):
 *        `%` header lines naming the columns and the time system, llh
 *        (degrees or d m s) or ECEF, calendar or week/seconds time, the
 *        quality flag, signed off-diagonal σ, velocity columns.
 *
 * The first byte picks the quality flags kept (the default 1, 2; all six;
 * fixed only), as a processing config's gnss.accept_q would; the rest goes
 * through detection and every GNSS reader (fuzz_gnss_series.hpp). The text
 * reader and the stream reader of .pos must also agree on the whole file.
 */
#include <cstddef>
#include <cstdint>
#include <sstream>

#include "fuzz_gnss_series.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace strapgrav;
  using namespace strapgrav::fuzz;
  if (size == 0) return 0;
  static const PosReadOptions options[] = {{}, {{1, 2, 3, 4, 5, 6}}, {{1}}};
  const PosReadOptions& pos = options[data[0] % 3];
  const std::string bytes = fuzz_bytes(data + 1, size - 1);
  check_gnss_all_ways(bytes, pos, {});
  // Read as .pos whatever detection says: the reader's own checks on any text.
  PosFile text, stream;
  const bool by_text = fuzz_expect("read_rtklib_pos_text", [&] { text = read_rtklib_pos_text(bytes, "fuzz.pos", pos); });
  std::istringstream in(bytes);
  const bool by_stream = fuzz_expect("read_rtklib_pos", [&] { stream = read_rtklib_pos(in, "fuzz.pos", pos); });
  fuzz_require(by_text == by_stream, "the text and stream .pos readers disagree on acceptance");
  if (by_text)
    fuzz_require(text.fixes.size() == stream.fixes.size() && text.rejected_q == stream.rejected_q,
                 "the text and stream .pos readers read different fixes");
  return 0;
}
