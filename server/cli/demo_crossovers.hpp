/**
 * @file demo_crossovers.hpp
 * @brief The crossover part of `strapgrav demo` (server/cli/cmd_demo.cpp):
 *        flights that cross, and the crossover statistics before and after
 *        the campaign adjustment, read from the service.
 */
#pragma once

#include <cstdint>
#include <map>
#include <string>

#include "engine/simulation/scenario.hpp"
#include "server/cli/demo_client.hpp"

namespace strapgrav::cli::demo {

/**
 * @brief Turns an even-numbered flight of a campaign of single lines
 *        (--quick: one line, no ties) into a cross line: the same line
 *        flown 90° to the right through the middle of the others, so that
 *        each pair of flights crosses once (the crossover statistics need
 *        lines that cross; the flight's length stays the same). A pattern
 *        with ties crosses already (every tie crosses every line of every
 *        flight) and is left as it is.
 * @param s the flight's scenario
 * @param n the flight's number (1, 2, …)
 */
void make_cross_line(Scenario& s, int n);

/**
 * @brief Prints the crossovers of the campaign's lines (the first dozen)
 *        and the RMS of their differences before and after the adjustment,
 *        for the bias and the bias-and-drift models (GET
 *        /v1/campaigns/{cid}/crossovers[?model=bias-drift]).
 * @param names the flights' names by id (the crossovers name flights by id)
 */
void print_crossovers(DemoClient& api, std::int64_t cid, const std::map<std::string, std::string>& names);

}  // namespace strapgrav::cli::demo
