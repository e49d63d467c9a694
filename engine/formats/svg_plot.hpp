/**
 * @file svg_plot.hpp
 * @brief A small, self-contained SVG plot: axes with nice ticks and units,
 *        line series, a σ band as a filled polygon, markers, text labels
 *        and a legend. Written as inline SVG (no script, no font, no
 *        external reference: the only URL is the SVG namespace), so a page
 *        built from these opens offline under a strict
 *        Content-Security-Policy (the quality report, report_html.hpp).
 *
 * Long series are decimated when drawn (decimate_min_max): the plot keeps
 * at most kSvgMaxPointsPerPlot coordinates over all its series, each
 * series getting a share by its length, by keeping the minimum and maximum
 * of each bucket of consecutive points (a spike survives, unlike a stride).
 */
#pragma once

#include <cstddef>
#include <string>
#include <vector>

namespace strapgrav {

/// The most points one plot draws over all its series, bands and markers.
inline constexpr std::size_t kSvgMaxPointsPerPlot = 2000;

/// Escapes text for XML/HTML content and attribute values (& < > " ').
[[nodiscard]] std::string xml_escape(const std::string& text);

/**
 * @brief "Nice" tick positions covering [lo, hi]: steps of 1, 2 or 5 × 10^k,
 *        about `approx_count` of them (Heckbert, "Nice numbers for graph
 *        labels", Graphics Gems 1990). An empty or non-finite range gives one
 *        tick at lo (or none).
 */
[[nodiscard]] std::vector<double> nice_ticks(double lo, double hi, int approx_count = 6);

/**
 * @brief Indices of at most ~max_points points of y that keep the shape:
 *        per bucket of consecutive points the first minimum and maximum, in
 *        order (NaN points are kept as gaps, one per bucket). All indices
 *        when y has at most max_points.
 */
[[nodiscard]] std::vector<std::size_t> decimate_min_max(const std::vector<double>& y, std::size_t max_points);

/// One plot, drawn by svg().
class SvgPlot {
 public:
  /**
   * @param id      the plot's name (data-plot attribute; tests find plots by it)
   * @param title   shown above the plot
   * @param x_label x axis with its unit, e.g. "time since start, h"
   * @param y_label y axis with its unit, e.g. "δg down, mGal"
   */
  SvgPlot(std::string id, std::string title, std::string x_label, std::string y_label);

  /// Size in pixels (default 760 × 260).
  void set_size(double width_px, double height_px);
  /// Equal scale: one x unit is drawn x_scale times as long as one y unit
  /// (a map in lon/lat: x_scale = cos(latitude)); 0 (default): fill the area.
  void set_aspect(double x_scale);
  /// A polyline; NaN points break it. Empty label: not in the legend.
  void line(const std::string& label, const std::string& color, const std::vector<double>& x,
            const std::vector<double>& y, double width_px = 1.5);
  /// A filled band between lo and hi (e.g. value ± σ), drawn under the lines.
  void band(const std::string& label, const std::string& color, const std::vector<double>& x,
            const std::vector<double>& lo, const std::vector<double>& hi);
  /// Markers: "circle", "cross" or "square"; a non-empty tooltip per point is its <title>.
  void markers(const std::string& label, const std::string& color, const std::string& shape,
               const std::vector<double>& x, const std::vector<double>& y, double size_px = 4,
               const std::vector<std::string>& tooltips = {});
  /// A text label at a data position.
  void label(double x, double y, const std::string& text, const std::string& color = "#222");
  /// A note shown in the plot area (e.g. why a series is missing).
  void note(const std::string& text) { note_ = text; }

  /// The <svg> element.
  [[nodiscard]] std::string svg() const;

 private:
  struct Series {
    enum class Kind { kLine, kBand, kMarkers } kind;
    std::string label, color, shape;
    std::vector<double> x, y, y2;
    double size_px;
    std::vector<std::string> tooltips;
  };
  struct Label {
    double x, y;
    std::string text, color;
  };
  struct Frame;
  [[nodiscard]] Frame frame() const;
  void draw_axes(std::string& out, const Frame& f) const;
  void draw_series(std::string& out, const Frame& f, const Series& s, std::size_t budget) const;
  void draw_legend(std::string& out) const;

  std::string id_, title_, x_label_, y_label_, note_;
  double width_px_ = 760, height_px_ = 260, x_scale_ = 0;
  std::vector<Series> series_;
  std::vector<Label> labels_;
};

}  // namespace strapgrav
