/**
 * @file cross_coupling_variance.hpp
 * @brief The variance the accelerometer triad's non-orthogonality adds to
 *        the held vertical product's σ.
 *
 * The accelerometers read (I + M) f (body FRD, M off-diagonal). At the
 * pre-flight alignment the attitude absorbs the x and y axes' coupling to
 * f_z ≈ −g (m_xz·g, m_yz·g read as a tilt) and the held bias the rest.
 * When the aircraft then pitches by θ, that body-fixed x error gains a
 * vertical part m_xz·g·sinθ, and the z axis reads m_zx·f_x = m_zx·g·sinθ
 * more: the product keeps (m_xz + m_zx)·Δf_x + (m_yz + m_zy)·Δf_y, Δf the
 * change of the body's horizontal specific force since the pre-flight park
 * (mostly the pitch of cruise against the pitch on the ground: 2.5° is
 * Δf_x ≈ 0.43 m/s², with 12″ of non-orthogonality 2.5 mGal). A rigid
 * rotation of the triad (M antisymmetric) cancels: it is attitude. No
 * in-flight measurement separates the rest from δg_D (the pitch is constant
 * along a line), and the filter carries no such state, so without this term
 * an uncalibrated, thermally stable navigation-grade flight stated σ_D
 * 0.67 mGal beside 3.0 mGal of error (issue 13, defect 9;
 * tests/unit/processing/test_sigma_honesty).
 *
 * With the two symmetric parts independent, each of 1-σ σ_m
 * (imu.accel_cross_coupling_arcsec: the profile's class figure, or the
 * calibration's σ of its non-orthogonality), the term is σ_m·|LP(Δf_h)(t)|,
 * LP the product's low-pass; with the linear drift correction, of Δf_h
 * minus its linear interpolation to the post-flight park (what the
 * correction removes). The body specific force is that of the smoothed
 * trajectory, f^b = C_n^b (dv^n/dt − γ^n): at the low-pass's scale Coriolis
 * and transport terms (≈ 0.01 m/s²) change it by under 0.1 mGal.
 */
#pragma once

#include <vector>

#include "engine/calibration/calibration.hpp"
#include "engine/core/time_interval.hpp"
#include "engine/processing/processing_config.hpp"
#include "engine/processing/smoothed_epoch.hpp"

namespace strapgrav {

/**
 * @brief 1-σ of the vertical error the cross-coupling leaves at each time, m/s².
 * @param epochs           smoothed epochs in time order (velocity, attitude)
 * @param times_s          where it is wanted (time order not required)
 * @param statics          parked periods (the first and last are the references)
 * @param imu              the filter's IMU model (cross_coupling_sigma_rad())
 * @param filter_length_s  the product's low-pass length, s (> 0)
 * @param bridge           the linear drift correction ties the bias to the post-flight park too
 */
[[nodiscard]] std::vector<double> cross_coupling_sigma_mps2(const std::vector<SmoothedEpoch>& epochs,
                                                            const std::vector<double>& times_s,
                                                            const std::vector<TimeInterval>& statics,
                                                            const FilterImuModel& imu, double filter_length_s,
                                                            bool bridge);

/**
 * @brief What a look-up table over roll and pitch (TRP) leaves of the
 *        cross-coupling, rad: such a table corrects the error at the
 *        attitude the gravity direction has in the body, so in unaccelerated
 *        flight it corrects (m_xz + m_zx)·f_x and (m_yz + m_zy)·f_y with the
 *        rest; what is left is the noise of its slope over one node step Δ
 *        about level, two level values each of half the holds near level:
 *        2·σ_w/(g·sin Δ), σ_w the largest layer white σ
 *        (LutThermalLayers). NaN for tables without both attitude axes or
 *        without layers (the class figure then applies).
 */
[[nodiscard]] double table_cross_coupling_sigma_rad(const LookupTable& t);

/**
 * @brief The 1-σ with which a calibration estimated the z axis's
 *        non-orthogonality (the larger of zx and zy), rad: from a BSC/BSSC
 *        fit's covariance, the constant terms of a thermal BSC/BSSC, or a
 *        TRP look-up table's slope about level
 *        (table_cross_coupling_sigma_rad); NaN when the calibration does not
 *        estimate it (thermal z-bias, tables without roll and pitch).
 */
[[nodiscard]] double calibration_cross_coupling_sigma_rad(const CalibrationDocument& doc);

}  // namespace strapgrav
