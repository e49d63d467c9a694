// Averages of the pose-log holds (see pose_average.hpp).
#include "engine/calibration/pose_average.hpp"

#include <sstream>

#include "engine/core/error.hpp"

namespace strapgrav {

std::vector<PoseAverage> average_holds(const StaticIntervalDetector& det, const std::vector<LabHold>& holds,
                                       double guard_s) {
  std::vector<PoseAverage> out;
  for (const LabHold& h : holds) {
    if (h.pose.set == "settle") continue;
    PoseAverage p;
    p.hold = h;
    p.avg = det.average_window(h.t_start_s + guard_s, h.t_end_s - guard_s);
    if (p.avg.samples == 0) {
      std::ostringstream m;
      m.precision(12);
      m << "lut: hold " << h.index << " (" << h.pose.label << ", t = " << h.t_start_s << " … " << h.t_end_s
        << ") has no IMU data inside its window: does imu.csv belong to this poses.csv?";
      throw InputError(m.str());
    }
    out.push_back(p);
  }
  return out;
}

}  // namespace strapgrav
