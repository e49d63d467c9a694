// Writing a simulated lab session directory (see lab_session_directory.hpp).
#include "engine/simulation/lab_session_directory.hpp"

#include <filesystem>
#include <fstream>

#include "engine/calibration/pose_log.hpp"
#include "engine/formats/series_io.hpp"
#include "engine/simulation/lab_scenario.hpp"

namespace strapgrav {

namespace {
/// Streams samples into imu.csv.
class CsvLabSink final : public LabSink {
 public:
  explicit CsvLabSink(const std::string& path) : w_(path, true) {}
  void imu(const ImuSample& s) override { w_.write(s); }
  void close() { w_.close(); }

 private:
  ImuCsvWriter w_;
};
}  // namespace

void simulate_lab_to_directory(const LabSimulation& sim, const std::string& dir,
                               const std::function<void(double)>& progress) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) throw InputError(dir + ": cannot create directory: " + ec.message());
  const std::filesystem::path d(dir);
  {
    CsvLabSink sink((d / "imu.csv").string());
    sim.run(sink, progress);
    sink.close();
  }
  write_lab_poses_csv(sim.holds(), (d / "poses.csv").string());
  nlohmann::json j = to_json(sim.scenario());
  j["summary"] = sim.summary();
  std::ofstream out(d / "lab.json");
  out << j.dump(2) << "\n";
  if (!out) throw InputError((d / "lab.json").string() + ": write failed");
}

}  // namespace strapgrav
