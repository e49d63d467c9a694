/**
 * @file processing_config_example.hpp
 * @brief The complete, commented processing config that
 *        `strapgrav process --example-config` prints.
 */
#pragma once

#include <string>

namespace strapgrav {

/**
 * @brief Every key of the processing config (processing_config.hpp) with its
 *        default value, unit and meaning, as JSON with // comments (which
 *        read_processing_config accepts). Parsed, it is exactly
 *        default_processing_config(); tests/unit/processing/
 *        test_processing_config.cpp checks that and that no key is missing.
 */
[[nodiscard]] const std::string& processing_config_example_text();

}  // namespace strapgrav
