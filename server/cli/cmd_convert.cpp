// `strapgrav convert`: IMU files between imu.csv, SGB and Waypoint IMR
// (DESIGN.md "Field formats"); the input's format is found by its content.
#include <filesystem>
#include <iostream>

#include "engine/core/error.hpp"
#include "engine/formats/series_files.hpp"
#include "server/cli/commands.hpp"

namespace strapgrav::cli {

void add_convert(CLI::App& app, Registry& reg) {
  struct Opts {
    std::string in, out, to;
  };
  auto o = std::make_shared<Opts>();
  CLI::App* c = app.add_subcommand("convert", "Convert an IMU file between imu.csv, SGB and Waypoint IMR");
  c->add_option("--in", o->in, "IMU file in any supported format (found by its content)")
      ->required()
      ->check(CLI::ExistingFile);
  c->add_option("--out", o->out, "file to write")->required();
  c->add_option("--to", o->to, "csv | sgb | imr (default: from the extension of --out)")
      ->check(CLI::IsMember({"csv", "sgb", "imr"}));
  reg.push_back({c, [o]() {
    std::string to = o->to;
    if (to.empty()) {
      to = std::filesystem::path(o->out).extension().string();
      if (!to.empty()) to.erase(0, 1);
      if (to != "csv" && to != "sgb" && to != "imr")
        throw InputError("--to", "give --to csv|sgb|imr (the extension of --out, '" + to + "', names no format)");
    }
    ImuFormat from = ImuFormat::kCsv;
    const auto samples = read_imu_file(o->in, &from);
    write_imu_file(o->out, imu_format_from_string(to, "--to"), samples);
    std::cout << "converted " << samples.size() << " samples: " << o->in << " (" << to_string(from) << ") -> "
              << o->out << " (" << to << ")\n";
    return 0;
  }});
}

}  // namespace strapgrav::cli
