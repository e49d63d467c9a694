#include "engine/processing/processing_config_example.hpp"

namespace strapgrav {

const std::string& processing_config_example_text() {
  static const std::string text = R"(// strapgrav processing config: every key with its default. Delete what you
// do not change; unknown keys are an error. Units are in the key names.
{
  // IMU reference point -> GNSS antenna phase centre, body frame FRD
  // (x forward, y right, z down), metres.
  "lever_arm_m": [0.0, 0.0, 0.0],

  // The filter's sensor model: a documented profile (navigation-grade,
  // tactical-grade, ideal), optionally with its values overridden:
  //   "vrw_ug_per_rthz"             accelerometer white noise, µg/√Hz
  //   "arw_deg_per_rth"             gyro white noise, °/√h
  //   "accel_bias_ug"               a-priori 1-σ of the accelerometer biases, µg
  //   "accel_bias_rw_ug_per_rth"    accelerometer bias random walk, µg/√h
  //   "accel_bias_corr_time_s"      correlation time of that wander (Gauss–Markov), s; 0: a random
  //                                 walk. The lab session's wander in a look-up table uses it
  //                                 (navigation-grade: 28800)
  //   "gyro_bias_deg_per_h"         a-priori 1-σ of the gyro biases, °/h
  //   "gyro_bias_rw_deg_per_h_rth"  gyro bias random walk, °/h/√h
  //   "accel_thermal_residual"      part (0…1) of the profile's thermal accelerometer drift left in
  //                                 the data: 1 uncalibrated; unset, a calibration's own statement
  //                                 when process --calibration applies one (a thermal fit's
  //                                 coefficient σ, a table's layers), else 1.74/22 (the vertical σ
  //                                 carries it)
  //   "accel_cross_coupling_arcsec" 1-σ of the accelerometers' z-axis non-orthogonality to x and to y
  //                                 left in the data, arcsec: the profile's class figure uncalibrated
  //                                 (10.0 for navigation-grade), the calibration's σ when process
  //                                 --calibration applies one that estimates it (the vertical σ
  //                                 carries it)
  "imu": {"profile": "navigation-grade"},

  "filter": {
    "length_s": 120,   // product low-pass: the period passed at half amplitude, s
    "raw": false       // true: write the unfiltered smoother output instead
  },

  // Gravity at the parking positions, each element
  //   {"lat_deg": -33.39, "lon_deg": -70.79, "h_m": 480.0, "dg_mgal": 12.3}
  // with the disturbance "dg_mgal" (g − γ, mGal) or instead the absolute
  // "g_mgal" of a gravimeter tie, and optionally the horizontal components
  // "dgn_mgal", "dge_mgal" (deflection of the vertical). Without a reference
  // the closure is relative when the aircraft parks at one position.
  "reference": [],
  "reference_sigma_mgal": 0.1,   // 1-σ of the reference values in the filter, mGal

  // The gravity disturbance as a third-order Gauss–Markov process [N, E, D].
  "gravity": {
    "sigma_mgal": [30, 30, 30],        // a-priori 1-σ (RMS of a typical field at flight level)
    "correlation_km": [5, 5, 5],       // correlation distance
    "near_ground_band_m": 1000,        // below this height above the parking positions the rougher
                                       // near-ground process applies (0: off)
    "near_ground_correlation_km": 1    // its correlation distance along the 3-D path
  },

  "gnss": {
    "sigma_pos_m": [0.02, 0.02, 0.04],   // position 1-σ [N, E, D] where the file has none
    "sigma_vel_mps": [0.01, 0.01, 0.02], // velocity 1-σ [N, E, D] where the file has none
    "use_velocity": true,                // also update with the GNSS velocity
    "gate_chi2": 21.108,                 // innovation gate, χ² with 3 dof (p = 0.9999)
    "time_offset_s": 0,                  // s, ADDED to every GNSS time on reading: a known IMU/GNSS offset
                                         // (a GNSS file in UTC next to a GPS-time IMU: 18; a refused
                                         // flight's message names the value)
    "time_offset_check": true,           // estimate the IMU/GNSS offset from the motion; refuse above 0.5 s
    // "columns": {"time_s": "GPSTime", "lat_deg": "Latitude", "lon_deg": "Longitude", "h_m": "H-Ell"},
    //                                   // a GNSS CSV export's column names: gnss.csv's name -> the file's
    //                                   // (any of time_s lat_deg lon_deg h_m vn_mps ve_mps vd_mps sn_m se_m
    //                                   // sd_m svn_mps sve_mps svd_mps; units stay gnss.csv's)
    "delimiter": ","                     // its field separator: "," ";" "|" "tab" "space" (runs of blanks)
  },

  "covariance_rate_hz": 10,   // covariance propagation rate (mechanization runs at the IMU rate)
  "store_interval_s": 1,      // a smoother epoch at least this often (0: every covariance epoch)

  // Parked periods: zero-velocity updates and the errors of closure.
  "static": {
    "max_speed_mps": 0.05,   // GNSS speed below which the aircraft is parked
    "min_duration_s": 60,    // shortest parked period used
    "zupt_sigma_mps": 0.001  // zero-velocity update 1-σ
  },

  // Survey lines. With a plan from the crew ("plan"), the lines are the
  // plan's, with its names; without one, the straight and level legs of the
  // survey pattern, named L101, L102, ... across the main direction and
  // T1, T2, ... along it (ties); a line flown again gets .2, .3.
  "lines": {
    // "plan": "lines_plan.csv",    // the crew's line plan, relative to this file's directory:
    //                              // CSV name,lat1_deg,lon1_deg,lat2_deg,lon2_deg (end points),
    //                              // CSV name,start_s,end_s (time windows, the product's time base),
    //                              // or a GeoJSON FeatureCollection of LineStrings with a "name"
    "plan_max_cross_track_m": 200,  // with a plan: farthest from the planned line, m
    "plan_max_heading_dev_deg": 10, // with a plan: track from the line's direction (either way), deg
    "plan_min_coverage": 0.25,      // with a plan: a pass covers this fraction of the line (or window);
                                    // planned lines without one are reported as not flown

    // Straight and level legs (with and without a plan).
    "min_speed_mps": 30,           // slower is ground or a turn
    "max_track_rate_deg_s": 0.3,   // straight
    "max_vertical_speed_mps": 2,   // level (mean over the window)
    "window_s": 40,                // smoothing window of the rates
    "min_duration_s": 120,         // shortest leg kept (no plan)
    "trim_s": 10,                  // trimmed at both ends (no plan)
    "max_track_dev_deg": 5,        // deviation from the leg's mean track (no plan)
    "max_gap_s": 60,               // pieces of one line this close in time are one pass

    // Which legs are survey lines (no plan).
    "max_axis_dev_deg": 3,         // a leg's mean track from the pattern's main or cross axis (lines keep
                                   // their track within ~1 deg; map convergence across a 200-km block adds 1)
    "max_height_drop_m": 300,      // first/last legs this far below the survey height are
                                   // departure/approach legs
    "min_length_fraction": 0.3     // shortest leg of a direction, as a fraction of its longest
  },

  "drift_correction": false,    // remove the closure's drift linearly from the product
  "tie_to_reference": true,     // shift dgd so the pre-flight parked estimate equals its reference
  "hold_vertical_bias": true,   // hold the vertical accelerometer bias at its pre-flight parked value

  // The topographic (RTM) reduction, absent by default: the DEM's residual
  // terrain (fine heights minus their 30' moving average) is removed before
  // filtering and restored in the product (report.json "rtm" says so).
  // "rtm": {
  //   "dem": "dem.tif",            // GeoTIFF or ESRI ASCII grid, geographic, relative to this file
  //   "height_datum": "geoid",     // "ellipsoid" or "geoid" (required)
  //   "geoid_undulation_m": 47,    // with "geoid": N over the area, m
  //   "fine_arcsec": 15,           // residual heights' resolution
  //   "reference_arcmin": 30,      // reference surface width
  //   "density_kg_m3": 2670,
  //   "radius_km": 100,            // integration radius; the DEM must cover the track plus this
  //   "cache": "dem.rtm-lattice"   // lattice cache shared by the flights over this DEM (optional)
  // },

  "output": {
    "rate_hz": 1,               // rate of gravity.csv, Hz
    "report_html": false        // always write report.html, the quality report (as process --report)
  }
}
)";
  return text;
}

}  // namespace strapgrav
