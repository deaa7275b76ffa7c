#pragma once

/// @file svg_plot.hpp
/// @brief Minimal, dependency-free SVG plotting helper for duet's example programs.
///
/// Example code, not part of the duet library: it uses only the standard library and
/// writes simple line/point plots (axes with "nice" ticks, labels, title, legend and an
/// optional time colour bar) as standalone SVG documents.
///
/// @code
/// duet_examples::Plot plot;
/// plot.title = "Damped oscillator";
/// plot.x_label = "q";
/// plot.y_label = "p";
/// plot.series.push_back({xs, ys, "trajectory", "", true});  // coloured by time
/// duet_examples::write_svg(plot, "phase.svg");
/// @endcode

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdio>
#include <fstream>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

namespace duet_examples {

/// One polyline or point set of a plot.
///
/// Points whose x or y is NaN or infinite are skipped; the polyline is broken there.
/// A finite point with no finite neighbour is drawn as a small dot so it stays visible.
struct Series {
  std::vector<double> x;         ///< Abscissae; must have the same length as `y`.
  std::vector<double> y;         ///< Ordinates; must have the same length as `x`.
  std::string label;             ///< Legend text; an empty label gives no legend entry.
  std::string colour = "";       ///< CSS colour; empty picks the next palette colour.
  bool colour_by_time = false;   ///< Colour each segment along a time gradient (dark blue
                                 ///< to light grey, time = point index), ignoring `colour`.
  bool points = false;           ///< Also draw small circles at the points.
};

/// A whole figure: labels, the series to draw and the canvas size in pixels.
struct Plot {
  std::string title;             ///< Text above the plot; may be empty.
  std::string x_label;           ///< Text below the x axis; may be empty.
  std::string y_label;           ///< Text left of the y axis (rotated); may be empty.
  std::vector<Series> series;    ///< Drawn in order, later series on top.
  int width = 640;               ///< Canvas width in pixels (at least 200 is used).
  int height = 420;              ///< Canvas height in pixels (at least 150 is used).
  bool equal_axes = false;       ///< Widen one axis range so both axes share one scale.
};

namespace detail {

/// Escape the XML special characters of a text for use in element content or attributes.
/// @param text Raw text.
/// @return The text with `&`, `<`, `>`, `"` and `'` replaced by entities.
inline std::string escape_xml(const std::string& text) {
  std::string out;
  out.reserve(text.size());
  for (const char c : text) {
    switch (c) {
      case '&': out += "&amp;"; break;
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '"': out += "&quot;"; break;
      case '\'': out += "&apos;"; break;
      default: out += c; break;
    }
  }
  return out;
}

/// Make a printf result locale-proof and drop a negative sign on zero.
/// @param text Number as printed by std::snprintf.
/// @return The text with any decimal comma replaced by a point and "-0..." turned into "0...".
inline std::string normalise_number(std::string text) {
  std::replace(text.begin(), text.end(), ',', '.');
  if (text.size() > 1 && text[0] == '-' &&
      text.find_first_not_of("0.", 1) == std::string::npos) {
    text.erase(0, 1);
  }
  return text;
}

/// Format a pixel coordinate compactly (at most two decimals, trailing zeros dropped).
/// @param value Coordinate; clamped to +-1e6 so the output stays short.
/// @return The number as text, e.g. "12.5" or "300".
inline std::string fmt(double value) {
  value = std::clamp(value, -1e6, 1e6);
  char buf[48];
  std::snprintf(buf, sizeof buf, "%.2f", value);
  std::string text = normalise_number(buf);
  if (text.find('.') != std::string::npos) {
    text.erase(text.find_last_not_of('0') + 1);
    if (!text.empty() && text.back() == '.') text.pop_back();
  }
  return text == "-0" ? "0" : text;
}

/// Axis range with its tick positions.
struct AxisScale {
  double lo = 0.0;               ///< Lower end of the drawn range.
  double hi = 1.0;               ///< Upper end of the drawn range.
  std::vector<double> ticks;     ///< Tick values inside [lo, hi].
  int exponent = 0;              ///< Tick step is m * 10^exponent with m in {1, 2, 5}.
};

/// Format a tick value so that neighbouring ticks are distinguishable but short.
/// @param value Tick value.
/// @param axis Axis the tick belongs to (for the step exponent and magnitude).
/// @return Text such as "0.5", "-20", "1.5e+06"; all ticks of an axis in fixed notation
///         share one number of decimals.
inline std::string format_tick(double value, const AxisScale& axis) {
  double max_abs = 0.0;
  for (const double t : axis.ticks) max_abs = std::max(max_abs, std::abs(t));
  char buf[64];
  if (max_abs >= 1e6 || axis.exponent < -4) {
    if (value == 0.0) return "0";
    int digits = static_cast<int>(std::floor(std::log10(max_abs))) - axis.exponent + 1;
    digits = std::clamp(digits, 1, 17);
    std::snprintf(buf, sizeof buf, "%.*g", digits, value);
  } else {
    std::snprintf(buf, sizeof buf, "%.*f", std::max(0, -axis.exponent), value);
  }
  return normalise_number(buf);
}

/// Clamp a possibly overflowed bound back to the finite doubles.
/// @param value Bound, possibly +-inf.
/// @return value limited to [-max, max] of double.
inline double clamp_finite(double value) {
  constexpr double big = std::numeric_limits<double>::max();
  return std::clamp(value, -big, big);
}

/// Choose ~5 ticks at multiples of 1, 2 or 5 times a power of ten inside [lo, hi].
/// @param lo Lower end of the range (finite).
/// @param hi Upper end of the range (finite, > lo).
/// @return The scale with its ticks.
inline AxisScale make_axis(double lo, double hi) {
  AxisScale axis;
  axis.lo = lo;
  axis.hi = hi;
  const double half_span = hi / 2 - lo / 2;  // halves avoid overflow for huge ranges
  if (!(half_span > 0.0)) return axis;
  const int k0 = static_cast<int>(std::floor(std::log10(half_span) + std::log10(2.0)));
  double best_score = std::numeric_limits<double>::infinity();
  double best_first = 0.0;
  double best_last = -1.0;
  double best_m = 1.0;
  for (int k = k0 - 2; k <= k0 + 1; ++k) {
    for (const double m : {1.0, 2.0, 5.0}) {
      const double step = m * std::pow(10.0, k);
      if (!std::isfinite(step) || !(step > 0.0)) continue;
      const double first = std::ceil(lo / step);
      const double last = std::floor(hi / step);
      const double count = last - first + 1.0;
      const double score = std::abs(count - 5.0) + (count < 3.0 ? 10.0 : 0.0);
      if (score < best_score) {
        best_score = score;
        best_first = first;
        best_last = last;
        best_m = m;
        axis.exponent = k;
      }
    }
  }
  const double scale = std::pow(10.0, std::abs(axis.exponent));
  for (double i = best_first; i <= best_last && axis.ticks.size() < 50; i += 1.0) {
    // Divide by 10^|k| for negative k so that e.g. 3 * 0.1 prints as exactly 0.3.
    double value = axis.exponent < 0 ? (i * best_m) / scale : i * best_m * scale;
    if (std::abs(value) < 1e-9 * best_m * std::pow(10.0, axis.exponent)) value = 0.0;
    axis.ticks.push_back(value);
  }
  return axis;
}

/// Finite extent of a set of values.
struct Extent {
  double lo = std::numeric_limits<double>::infinity();   ///< Smallest finite value.
  double hi = -std::numeric_limits<double>::infinity();  ///< Largest finite value.
  bool any = false;                                      ///< Whether any value was finite.
};

/// Turn a data extent into a drawable range: pad degenerate ranges, add a 4% margin.
/// @param extent Finite extent of the data.
/// @return {lo, hi} with lo < hi, both finite.
inline std::pair<double, double> padded_range(const Extent& extent) {
  if (!extent.any) return {-0.04, 1.04};
  double lo = extent.lo;
  double hi = extent.hi;
  const double max_abs = std::max(std::abs(lo), std::abs(hi));
  if (!(hi / 2 - lo / 2 > 0.5e-12 * max_abs) || hi == lo) {
    const double pad = max_abs > 0.0 ? 0.1 * max_abs : 1.0;
    lo = clamp_finite(lo - pad);
    hi = clamp_finite(hi + pad);
  }
  const double margin = 0.08 * (hi / 2 - lo / 2);
  return {clamp_finite(lo - margin), clamp_finite(hi + margin)};
}

/// Pixel geometry of the plot area plus the two axis scales.
struct Frame {
  double left = 0.0;    ///< x pixel of the plot area's left edge.
  double top = 0.0;     ///< y pixel of the plot area's top edge.
  double width = 1.0;   ///< Plot area width in pixels.
  double height = 1.0;  ///< Plot area height in pixels.
  AxisScale x;          ///< Horizontal scale.
  AxisScale y;          ///< Vertical scale.

  /// Map a data x value to a pixel x.
  /// @param v Data value.
  /// @return Pixel coordinate.
  double px(double v) const { return left + (v / 2 - x.lo / 2) / (x.hi / 2 - x.lo / 2) * width; }

  /// Map a data y value to a pixel y (upwards in data is upwards on screen).
  /// @param v Data value.
  /// @return Pixel coordinate.
  double py(double v) const {
    return top + height - (v / 2 - y.lo / 2) / (y.hi / 2 - y.lo / 2) * height;
  }
};

/// Colour of the time gradient at a fraction of the way through.
/// @param t Fraction in [0, 1]: 0 is dark blue (start), 1 light grey (end).
/// @return A "#rrggbb" colour.
inline std::string time_colour(double t) {
  t = std::clamp(t, 0.0, 1.0);
  const double from[3] = {11.0, 42.0, 111.0};   // #0b2a6f dark blue
  const double to[3] = {211.0, 211.0, 211.0};   // #d3d3d3 light grey
  unsigned rgb[3];
  for (int i = 0; i < 3; ++i) {
    rgb[i] = static_cast<unsigned>(std::lround(from[i] + t * (to[i] - from[i])));
  }
  char buf[8];
  std::snprintf(buf, sizeof buf, "#%02x%02x%02x", rgb[0], rgb[1], rgb[2]);
  return buf;
}

/// Palette used for series without an explicit colour (matplotlib's "tab10").
/// @param index Running index of palette-coloured series.
/// @return A "#rrggbb" colour.
inline std::string palette_colour(std::size_t index) {
  static constexpr const char* palette[] = {"#1f77b4", "#ff7f0e", "#2ca02c", "#d62728",
                                            "#9467bd", "#8c564b", "#e377c2", "#7f7f7f",
                                            "#bcbd22", "#17becf"};
  return palette[index % (sizeof palette / sizeof palette[0])];
}

/// Whether point i of a series has finite coordinates.
/// @param s Series.
/// @param i Point index (< s.x.size()).
/// @return true if both x[i] and y[i] are finite.
inline bool finite_at(const Series& s, std::size_t i) {
  return std::isfinite(s.x[i]) && std::isfinite(s.y[i]);
}

/// Append an SVG circle.
/// @param out Output stream.
/// @param cx Centre x in pixels.
/// @param cy Centre y in pixels.
/// @param r Radius in pixels.
/// @param fill CSS colour (already escaped).
inline void put_circle(std::ostringstream& out, double cx, double cy, double r,
                       const std::string& fill) {
  out << "<circle cx=\"" << fmt(cx) << "\" cy=\"" << fmt(cy) << "\" r=\"" << fmt(r)
      << "\" fill=\"" << fill << "\"/>\n";
}

/// Append the SVG elements drawing one series inside the plot area.
/// @param out Output stream.
/// @param s Series to draw.
/// @param colour Escaped CSS colour (unused when s.colour_by_time).
/// @param frame Plot geometry.
inline void draw_series(std::ostringstream& out, const Series& s, const std::string& colour,
                        const Frame& frame) {
  const std::size_t n = s.x.size();
  if (n == 0) return;
  const double last = n > 1 ? static_cast<double>(n - 1) : 1.0;
  auto point_colour = [&](std::size_t i) {
    return s.colour_by_time ? time_colour(static_cast<double>(i) / last) : colour;
  };
  // (Strings are built by appending: GCC 12 at -O2/-O3 gives a false -Wrestrict on
  // `"literal" + std::string&&`.)
  auto xy = [&](std::size_t i) {
    std::string text = fmt(frame.px(s.x[i]));
    text += ',';
    text += fmt(frame.py(s.y[i]));
    return text;
  };
  const char* stroke_style =
      "\" fill=\"none\" stroke-width=\"1.6\" stroke-linejoin=\"round\" stroke-linecap=\"round\"/>\n";

  if (s.colour_by_time) {
    // Segments are grouped into runs of equal quantised colour to keep the file small.
    constexpr int levels = 96;
    int run_level = -1;
    std::string d;
    auto flush = [&]() {
      if (!d.empty()) {
        out << "<path stroke=\""
            << time_colour((run_level + 0.5) / static_cast<double>(levels)) << "\" d=\"" << d
            << stroke_style;
      }
      d.clear();
      run_level = -1;
    };
    for (std::size_t i = 0; i + 1 < n; ++i) {
      if (!finite_at(s, i) || !finite_at(s, i + 1)) {
        flush();
        continue;
      }
      const double t = (static_cast<double>(i) + 0.5) / last;
      const int level = std::min(levels - 1, static_cast<int>(t * levels));
      if (level != run_level) {
        flush();  // leaves d empty
        run_level = level;
        d += 'M';
        d += xy(i);
      }
      d += " L";
      d += xy(i + 1);
    }
    flush();
  } else {
    std::string d;
    for (std::size_t i = 0; i < n; ++i) {
      if (!finite_at(s, i)) continue;
      const bool joined = i > 0 && finite_at(s, i - 1);
      d += joined ? " L" : (d.empty() ? "M" : " M");
      d += xy(i);
    }
    if (!d.empty()) out << "<path stroke=\"" << colour << "\" d=\"" << d << stroke_style;
  }

  for (std::size_t i = 0; i < n; ++i) {
    if (!finite_at(s, i)) continue;
    const bool isolated = (i == 0 || !finite_at(s, i - 1)) && (i + 1 >= n || !finite_at(s, i + 1));
    if (s.points || isolated) {
      put_circle(out, frame.px(s.x[i]), frame.py(s.y[i]), s.points ? 2.5 : 2.0, point_colour(i));
    }
  }
}

/// Rough rendered width of a text in pixels (sans-serif, ~0.6 em per character).
/// @param text Text.
/// @param font_size Font size in pixels.
/// @return Estimated width in pixels.
inline double text_width(const std::string& text, double font_size) {
  return 0.6 * font_size * static_cast<double>(text.size());
}

/// Append a text element.
/// @param out Output stream.
/// @param x Anchor x in pixels.
/// @param y Baseline y in pixels.
/// @param text Raw text (escaped here).
/// @param size Font size in pixels.
/// @param extra Extra attributes, e.g. "text-anchor=\"middle\"".
inline void put_text(std::ostringstream& out, double x, double y, const std::string& text,
                     double size, const std::string& extra) {
  out << "<text x=\"" << fmt(x) << "\" y=\"" << fmt(y) << "\" font-size=\"" << fmt(size) << "\" "
      << extra << ">" << escape_xml(text) << "</text>\n";
}

}  // namespace detail

/// Render a plot as a standalone SVG document.
///
/// Draws a framed plot area with about five "nice" ticks (1, 2 or 5 times a power of ten)
/// and tick labels on each axis, light grid lines, the axis labels, the title, a legend of
/// the labelled series (inside the plot area, in the corner hiding the fewest points) and, if any series is coloured by
/// time, a vertical colour bar titled "time" to the right of the plot area. Non-finite
/// points are skipped, a degenerate (single-valued) range is padded, and a plot without
/// finite data gets the range [0, 1].
/// @param plot Figure to render.
/// @return The SVG document text.
/// @throws std::invalid_argument if a series has x and y of different lengths.
inline std::string to_svg(const Plot& plot) {
  namespace d = detail;
  const double width = static_cast<double>(std::max(plot.width, 200));
  const double height = static_cast<double>(std::max(plot.height, 150));

  d::Extent ex;
  d::Extent ey;
  bool any_time = false;
  for (const Series& s : plot.series) {
    if (s.x.size() != s.y.size()) {
      throw std::invalid_argument("duet_examples::to_svg: series '" + s.label + "' has " +
                                  std::to_string(s.x.size()) + " x values but " +
                                  std::to_string(s.y.size()) + " y values");
    }
    any_time = any_time || s.colour_by_time;
    for (std::size_t i = 0; i < s.x.size(); ++i) {
      if (!d::finite_at(s, i)) continue;
      ex = {std::min(ex.lo, s.x[i]), std::max(ex.hi, s.x[i]), true};
      ey = {std::min(ey.lo, s.y[i]), std::max(ey.hi, s.y[i]), true};
    }
  }

  d::Frame frame;
  {
    const auto [xlo, xhi] = d::padded_range(ex);
    const auto [ylo, yhi] = d::padded_range(ey);
    frame.x = d::make_axis(xlo, xhi);
    frame.y = d::make_axis(ylo, yhi);
  }

  // Margins: room for the tick labels, axis labels, title and colour bar.
  double y_tick_width = 0.0;
  for (const double t : frame.y.ticks) {
    y_tick_width = std::max(y_tick_width, d::text_width(d::format_tick(t, frame.y), 11.0));
  }
  const double margin_left = (plot.y_label.empty() ? 10.0 : 30.0) + y_tick_width + 12.0;
  const double margin_right = any_time ? 74.0 : 20.0;
  const double margin_top = plot.title.empty() ? 14.0 : 38.0;
  const double margin_bottom = plot.x_label.empty() ? 32.0 : 52.0;
  frame.left = margin_left;
  frame.top = margin_top;
  frame.width = std::max(20.0, width - margin_left - margin_right);
  frame.height = std::max(20.0, height - margin_top - margin_bottom);

  if (plot.equal_axes) {
    // Half-spans per pixel; widen the axis with the finer scale around its centre.
    const double ux = (frame.x.hi / 2 - frame.x.lo / 2) / frame.width;
    const double uy = (frame.y.hi / 2 - frame.y.lo / 2) / frame.height;
    const double u = std::max(ux, uy);
    auto widen = [u](const d::AxisScale& a, double pixels) {
      const double centre = a.lo / 2 + a.hi / 2;
      const double half = u * pixels;
      return d::make_axis(d::clamp_finite(centre - half), d::clamp_finite(centre + half));
    };
    frame.x = widen(frame.x, frame.width);
    frame.y = widen(frame.y, frame.height);
  }

  const double right = frame.left + frame.width;
  const double bottom = frame.top + frame.height;
  const std::string font = "font-family=\"DejaVu Sans, Helvetica, Arial, sans-serif\"";

  std::ostringstream out;
  out << "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
      << "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" << d::fmt(width) << "\" height=\""
      << d::fmt(height) << "\" viewBox=\"0 0 " << d::fmt(width) << ' ' << d::fmt(height) << "\" "
      << font << ">\n";
  out << "<defs>\n<clipPath id=\"duet-plot-area\"><rect x=\"" << d::fmt(frame.left) << "\" y=\""
      << d::fmt(frame.top) << "\" width=\"" << d::fmt(frame.width) << "\" height=\""
      << d::fmt(frame.height) << "\"/></clipPath>\n";
  if (any_time) {
    out << "<linearGradient id=\"duet-time-h\" x1=\"0\" y1=\"0\" x2=\"1\" y2=\"0\">"
        << "<stop offset=\"0\" stop-color=\"" << d::time_colour(0.0) << "\"/><stop offset=\"1\" "
        << "stop-color=\"" << d::time_colour(1.0) << "\"/></linearGradient>\n"
        << "<linearGradient id=\"duet-time-v\" x1=\"0\" y1=\"1\" x2=\"0\" y2=\"0\">"
        << "<stop offset=\"0\" stop-color=\"" << d::time_colour(0.0) << "\"/><stop offset=\"1\" "
        << "stop-color=\"" << d::time_colour(1.0) << "\"/></linearGradient>\n";
  }
  out << "</defs>\n";
  out << "<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n";

  // Grid, ticks and tick labels.
  out << "<g stroke=\"#ebebeb\" stroke-width=\"1\">\n";
  for (const double t : frame.x.ticks) {
    const std::string px = d::fmt(frame.px(t));
    out << "<line x1=\"" << px << "\" y1=\"" << d::fmt(frame.top) << "\" x2=\"" << px
        << "\" y2=\"" << d::fmt(bottom) << "\"/>\n";
  }
  for (const double t : frame.y.ticks) {
    const std::string py = d::fmt(frame.py(t));
    out << "<line x1=\"" << d::fmt(frame.left) << "\" y1=\"" << py << "\" x2=\"" << d::fmt(right)
        << "\" y2=\"" << py << "\"/>\n";
  }
  out << "</g>\n<g stroke=\"#333333\" stroke-width=\"1\">\n";
  for (const double t : frame.x.ticks) {
    const std::string px = d::fmt(frame.px(t));
    out << "<line x1=\"" << px << "\" y1=\"" << d::fmt(bottom) << "\" x2=\"" << px << "\" y2=\""
        << d::fmt(bottom + 5) << "\"/>\n";
  }
  for (const double t : frame.y.ticks) {
    const std::string py = d::fmt(frame.py(t));
    out << "<line x1=\"" << d::fmt(frame.left - 5) << "\" y1=\"" << py << "\" x2=\""
        << d::fmt(frame.left) << "\" y2=\"" << py << "\"/>\n";
  }
  out << "</g>\n<g fill=\"#222222\">\n";
  for (const double t : frame.x.ticks) {
    d::put_text(out, frame.px(t), bottom + 18, d::format_tick(t, frame.x), 11,
                "text-anchor=\"middle\"");
  }
  for (const double t : frame.y.ticks) {
    d::put_text(out, frame.left - 8, frame.py(t) + 4, d::format_tick(t, frame.y), 11,
                "text-anchor=\"end\"");
  }
  out << "</g>\n";

  // Data, clipped to the plot area.
  out << "<g clip-path=\"url(#duet-plot-area)\">\n";
  std::vector<std::string> colours;
  std::size_t palette_index = 0;
  for (const Series& s : plot.series) {
    std::string colour;
    if (s.colour_by_time) {
      colour = d::time_colour(0.0);
    } else if (s.colour.empty()) {
      colour = d::palette_colour(palette_index++);
    } else {
      colour = d::escape_xml(s.colour);
    }
    colours.push_back(colour);
    d::draw_series(out, s, colour, frame);
  }
  out << "</g>\n";

  // Frame on top of the data.
  out << "<rect x=\"" << d::fmt(frame.left) << "\" y=\"" << d::fmt(frame.top) << "\" width=\""
      << d::fmt(frame.width) << "\" height=\"" << d::fmt(frame.height)
      << "\" fill=\"none\" stroke=\"#333333\" stroke-width=\"1\"/>\n";

  // Title and axis labels.
  if (!plot.title.empty()) {
    d::put_text(out, frame.left + frame.width / 2, 24, plot.title, 15,
                "text-anchor=\"middle\" font-weight=\"bold\" fill=\"#111111\"");
  }
  if (!plot.x_label.empty()) {
    d::put_text(out, frame.left + frame.width / 2, bottom + 40, plot.x_label, 13,
                "text-anchor=\"middle\" fill=\"#111111\"");
  }
  if (!plot.y_label.empty()) {
    const double cy = frame.top + frame.height / 2;
    std::string attributes = "text-anchor=\"middle\" fill=\"#111111\" transform=\"rotate(-90 18 ";
    attributes += d::fmt(cy);
    attributes += ")\"";
    d::put_text(out, 18, cy, plot.y_label, 13, attributes);
  }

  // Legend of the labelled series, inside the plot area.
  std::vector<std::size_t> entries;
  double label_width = 0.0;
  for (std::size_t i = 0; i < plot.series.size(); ++i) {
    if (plot.series[i].label.empty()) continue;
    entries.push_back(i);
    label_width = std::max(label_width, d::text_width(plot.series[i].label, 12.0));
  }
  if (!entries.empty()) {
    const double row = 18.0;
    const double box_w = 8.0 + 26.0 + 6.0 + label_width + 8.0;
    const double box_h = 8.0 + row * static_cast<double>(entries.size());
    // Put the legend in the corner covering the fewest data points (top right on ties).
    double bx = right - box_w - 8.0;
    double by = frame.top + 8.0;
    std::size_t best_covered = std::numeric_limits<std::size_t>::max();
    const double corner_x[4] = {right - box_w - 8.0, frame.left + 8.0, right - box_w - 8.0,
                                frame.left + 8.0};
    const double corner_y[4] = {frame.top + 8.0, frame.top + 8.0, bottom - box_h - 8.0,
                                bottom - box_h - 8.0};
    for (int c = 0; c < 4; ++c) {
      std::size_t covered = 0;
      for (const Series& s : plot.series) {
        for (std::size_t i = 0; i < s.x.size(); ++i) {
          if (!d::finite_at(s, i)) continue;
          const double px = frame.px(s.x[i]);
          const double py = frame.py(s.y[i]);
          if (px >= corner_x[c] - 4.0 && px <= corner_x[c] + box_w + 4.0 &&
              py >= corner_y[c] - 4.0 && py <= corner_y[c] + box_h + 4.0) {
            ++covered;
          }
        }
      }
      if (covered < best_covered) {
        best_covered = covered;
        bx = corner_x[c];
        by = corner_y[c];
      }
    }
    out << "<rect x=\"" << d::fmt(bx) << "\" y=\"" << d::fmt(by) << "\" width=\"" << d::fmt(box_w)
        << "\" height=\"" << d::fmt(box_h)
        << "\" rx=\"3\" fill=\"white\" fill-opacity=\"0.85\" stroke=\"#bbbbbb\"/>\n";
    for (std::size_t k = 0; k < entries.size(); ++k) {
      const Series& s = plot.series[entries[k]];
      const double cy = by + 4.0 + row * (static_cast<double>(k) + 0.5);
      const double sx = bx + 8.0;
      if (s.colour_by_time) {
        out << "<rect x=\"" << d::fmt(sx) << "\" y=\"" << d::fmt(cy - 1.5)
            << "\" width=\"26\" height=\"3\" fill=\"url(#duet-time-h)\"/>\n";
      } else {
        out << "<line x1=\"" << d::fmt(sx) << "\" y1=\"" << d::fmt(cy) << "\" x2=\""
            << d::fmt(sx + 26) << "\" y2=\"" << d::fmt(cy) << "\" stroke=\"" << colours[entries[k]]
            << "\" stroke-width=\"1.6\"/>\n";
      }
      if (s.points) {
        d::put_circle(out, sx + 13, cy, 2.5,
                      s.colour_by_time ? d::time_colour(0.5) : colours[entries[k]]);
      }
      d::put_text(out, sx + 32, cy + 4, s.label, 12, "fill=\"#222222\"");
    }
  }

  // Colour bar for time-coloured series: start (dark blue) at the bottom, end at the top.
  if (any_time) {
    const double bar_h = std::min(frame.height * 0.6, 220.0);
    const double bar_x = right + 16.0;
    const double bar_y = frame.top + (frame.height - bar_h) / 2;
    d::put_text(out, bar_x + 6, bar_y - 8, "time", 12, "text-anchor=\"middle\" fill=\"#222222\"");
    out << "<rect x=\"" << d::fmt(bar_x) << "\" y=\"" << d::fmt(bar_y)
        << "\" width=\"12\" height=\"" << d::fmt(bar_h)
        << "\" fill=\"url(#duet-time-v)\" stroke=\"#333333\" stroke-width=\"0.8\"/>\n";
    d::put_text(out, bar_x + 16, bar_y + 4, "end", 10, "fill=\"#222222\"");
    d::put_text(out, bar_x + 16, bar_y + bar_h + 3, "start", 10, "fill=\"#222222\"");
  }

  out << "</svg>\n";
  return out.str();
}

/// Render a plot and write it to a file.
/// @param plot Figure to render.
/// @param path Destination file; overwritten if it exists.
/// @throws std::runtime_error naming `path` if the file cannot be opened or written.
inline void write_svg(const Plot& plot, const std::string& path) {
  const std::string svg = to_svg(plot);
  std::ofstream file(path, std::ios::binary | std::ios::trunc);
  if (!file) throw std::runtime_error("duet_examples::write_svg: cannot open '" + path + "'");
  file << svg;
  file.close();
  if (!file) throw std::runtime_error("duet_examples::write_svg: cannot write '" + path + "'");
}

}  // namespace duet_examples
