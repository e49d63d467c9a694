/**
 * @file lut_build.hpp
 * @brief Builds the look-up table of engine/calibration/lookup_table.hpp from
 *        the averaged holds (METHODS.md, "Thermal calibration", steps 2–4):
 *        the error of every sample (measured − true, the true specific force
 *        with the deflection of engine/calibration/deflection_estimate.hpp),
 *        regridded and smoothed.
 *
 * (4) Regridding and smoothing. The grid spans the samples (or given
 * ranges) with the given steps (shrunk so that nodes fall on both ends).
 * Regrid: at each node a local-linear kernel regression of the samples
 * (Gaussian kernel of bandwidth h_k = regrid_bandwidth × max(sample
 * spacing, step) per axis, truncated at 4 h, a tiny ridge on the gradient)
 * — exact for linear variations, at the edges too, and close to
 * interpolation between the temperature layers. Nodes with no sample within
 * the kernel are "uncovered" and take the value of the nearest covered
 * node. Smooth: a separable Gaussian low-pass of σ_k (axis units; 0 = none),
 * along each axis a Gaussian-weighted local-linear fit at every node: in
 * the interior exactly the Gaussian convolution, and at the edges free of
 * the bias a truncated, renormalised kernel gives to trends, so that linear
 * (multilinear) variations pass unchanged up to the boundary (Fan & Gijbels,
 * "Local Polynomial Modelling and Its Applications", 1996, ch. 3). Along
 * the temperature axis the fit is local-quadratic: quadratics pass
 * unchanged and a cubic keeps its slope, where a local-linear fit of the
 * σ that averages the lab's wander (LutOptions::t) would shift the value by
 * ½·f''·σ² (1.8 µg over 25 °C on the cubic sensor of
 * tests/data/lab_lut_64h.json).
 *
 * (5) Temperature layers (LutThermalLayers): with two or more oven set
 * points, the z table rebuilt from each set point's indicator and read
 * level at every temperature node — the weights of the layers in the
 * table, which the processing's σ needs (thermal_calibration_variance.hpp).
 */
#pragma once

#include <vector>

#include "engine/calibration/lookup_table.hpp"
#include "engine/calibration/pose_average.hpp"

namespace strapgrav {

/**
 * @brief Builds the table from the averaged holds (see the file comment).
 * @throws InputError naming what is missing (no samples, no gravity, no
 *         level poses for the deflection, no latitude for the gyro table)
 */
[[nodiscard]] LookupTable build_lut(const std::vector<PoseAverage>& poses, const LutOptions& o);

}  // namespace strapgrav
