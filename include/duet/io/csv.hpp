#pragma once

/// @file
/// @brief CSV recordings: a header row of channel names, then one frame per line.

#include <duet/core/error.hpp>
#include <duet/core/recording.hpp>
#include <duet/core/types.hpp>
#include <duet/io/detail/text.hpp>

#include <Eigen/Core>

#include <array>
#include <charconv>
#include <cmath>
#include <cstddef>
#include <filesystem>
#include <optional>
#include <set>
#include <string>
#include <string_view>
#include <system_error>
#include <vector>

namespace duet {

/// @brief Settings of the CSV reader.
/// @ingroup io
struct CsvOptions {
  /// Seconds between frames. When set it is the recording's frame period, and a `time` column,
  /// if the file has one, must agree with it (see duet::parse_csv()). When unset the period
  /// comes from the `time` column, which the file must then have.
  std::optional<double> frame_period = std::nullopt;
  /// How far a time may lie from the even grid `time[0] + t·period`, as a fraction of the
  /// period; finite and in [0, 0.5]. The default, a quarter frame, accepts times printed
  /// with a few decimals (120 Hz times printed with 4 decimals are off by at most 0.6 %) and
  /// rejects a dropped or repeated frame.
  double time_tolerance = 0.25;
  /// The layout given to the recording (a CSV file does not store it).
  ChannelLayout layout = ChannelLayout::Scalars;
};

namespace detail {

/// Empty if `name` is a valid CSV channel name; otherwise what is wrong with it.
inline std::string csv_name_problem(std::string_view name) {
  if (name.empty()) return "is empty";
  if (name.find_first_of(",\"\r\n") != std::string_view::npos)
    return "contains a comma, a double quote or a line break";
  if (name.front() == ' ' || name.front() == '\t' || name.back() == ' ' || name.back() == '\t')
    return "starts or ends with a space or tab";
  return {};
}

/// Parses CSV text; `where` starts every message, `source` names the text.
inline Recording csv_parse(std::string_view text, std::string_view source,
                           const CsvOptions& options, const char* where) {
  require(!options.frame_period ||
              (std::isfinite(*options.frame_period) && *options.frame_period > 0.0),
          where, "CsvOptions::frame_period is ", options.frame_period.value_or(0.0),
          " (expected a positive number of seconds)");
  require(std::isfinite(options.time_tolerance) && options.time_tolerance >= 0.0 &&
              options.time_tolerance <= 0.5,
          where, "CsvOptions::time_tolerance is ", options.time_tolerance,
          " (expected a fraction of the frame period in [0, 0.5])");
  const std::string file = "'" + std::string(source) + "'";
  if (text.substr(0, 3) == "\xEF\xBB\xBF") text.remove_prefix(3);  // a UTF-8 byte order mark
  require<FormatError>(!text.empty(), where, file,
                       " is empty (expected a header row of channel names)");

  std::size_t pos = 0;
  Index line = 0;
  // The next line without its '\n' and one trailing '\r'; false at the end of the text.
  const auto next_line = [&](std::string_view& row) {
    if (pos >= text.size()) return false;
    const std::size_t newline = text.find('\n', pos);
    const std::size_t end = newline == std::string_view::npos ? text.size() : newline;
    row = text.substr(pos, end - pos);
    if (!row.empty() && row.back() == '\r') row.remove_suffix(1);
    pos = newline == std::string_view::npos ? text.size() : newline + 1;
    ++line;
    return true;
  };

  std::string_view row;
  next_line(row);
  std::vector<std::string> names;
  std::vector<std::size_t> name_columns;
  for (std::size_t start = 0;;) {
    const std::size_t comma = row.find(',', start);
    const std::size_t stop = comma == std::string_view::npos ? row.size() : comma;
    names.emplace_back(row.substr(start, stop - start));
    name_columns.push_back(start + 1);
    if (comma == std::string_view::npos) break;
    start = comma + 1;
  }
  const bool has_time = names.front() == "time";
  const std::size_t fields = names.size();
  std::set<std::string_view> seen;
  for (std::size_t f = has_time ? 1 : 0; f < fields; ++f) {
    const std::string problem = csv_name_problem(names[f]);
    require<FormatError>(problem.empty(), where, file, ": line 1, column ", name_columns[f],
                         " (field ", f + 1, ") is the channel name ", quoted_field(names[f]),
                         ", which ", problem,
                         " (expected a non-empty name without commas, quotes, line breaks or "
                         "surrounding spaces)");
    require<FormatError>(seen.insert(names[f]).second, where, file, ": line 1, column ",
                         name_columns[f], " (field ", f + 1, ") repeats the channel name ",
                         quoted_field(names[f]), " (expected unique names)");
  }
  const std::size_t channels = fields - (has_time ? 1 : 0);
  require<FormatError>(channels > 0, where, file,
                       ": line 1 names no channels (expected a header row of channel names, "
                       "optionally after a first column 'time')");

  std::vector<double> values;
  std::vector<double> times;
  std::vector<Index> time_lines;
  while (next_line(row)) {
    require<FormatError>(!row.empty(), where, file, ": line ", line, " is blank (expected ",
                         fields, " comma-separated fields)");
    std::size_t field = 0;
    for (std::size_t start = 0;;) {
      const std::size_t comma = row.find(',', start);
      const std::size_t stop = comma == std::string_view::npos ? row.size() : comma;
      require<FormatError>(field < fields, where, file, ": line ", line, ", column ", start + 1,
                           " starts field ", field + 1, " (expected ", fields,
                           " fields, as the header names)");
      const std::string_view text_field = row.substr(start, stop - start);
      const std::optional<double> value = finite_number(text_field);
      require<FormatError>(value.has_value(), where, file, ": line ", line, ", column ",
                           start + 1, " (field ", field + 1, ", ", quoted_field(names[field]),
                           ") is ", quoted_field(text_field),
                           " (expected a finite decimal number filling the field)");
      if (has_time && field == 0) {
        times.push_back(*value);
        time_lines.push_back(line);
      } else {
        values.push_back(*value);
      }
      ++field;
      if (comma == std::string_view::npos) break;
      start = comma + 1;
    }
    require<FormatError>(field == fields, where, file, ": line ", line, ", column ",
                         row.size() + 1, " ends the line after ", field, " fields (expected ",
                         fields, ", as the header names)");
  }
  const Index frames = static_cast<Index>(values.size() / channels);
  require<FormatError>(frames > 0, where, file,
                       " has a header but no frames (expected at least one line of values)");

  double period = options.frame_period.value_or(0.0);
  if (has_time) {
    for (std::size_t t = 1; t < times.size(); ++t)
      require<FormatError>(times[t] > times[t - 1], where, file, ": line ", time_lines[t],
                           ", column 1 (field 1, 'time') is ", times[t],
                           " (expected a time after the previous line's ", times[t - 1], ")");
    if (!options.frame_period) {
      require<FormatError>(frames > 1, where, file,
                           " has one frame, so its time column gives no frame period "
                           "(expected CsvOptions::frame_period or at least two frames)");
      // The times duet writes are exactly t·Δ: then Δ is the period, bit for bit.
      const double step = times[1] - times[0];
      bool grid = times[0] == 0.0;
      for (std::size_t t = 2; grid && t < times.size(); ++t)
        grid = times[t] == static_cast<double>(t) * step;
      period = grid ? step : (times.back() - times.front()) / static_cast<double>(frames - 1);
      require<FormatError>(std::isfinite(period) && period > 0.0, where, file,
                           ": the time column gives the frame period ", period,
                           " s (expected a positive finite number)");
    }
    for (std::size_t t = 0; t < times.size(); ++t) {
      const double off = times[t] - (times[0] + static_cast<double>(t) * period);
      require<FormatError>(std::abs(off) <= options.time_tolerance * period, where, file,
                           ": line ", time_lines[t], ", column 1 (field 1, 'time') is ",
                           times[t], ", ", off, " s from the even grid of period ", period,
                           " s (expected at most CsvOptions::time_tolerance = ",
                           options.time_tolerance, " of a period)");
    }
  } else {
    require<FormatError>(options.frame_period.has_value(), where, file,
                         " has no 'time' column (expected a first column 'time' in seconds, "
                         "or CsvOptions::frame_period)");
  }

  Recording r;
  r.frames = Eigen::Map<const Matrix>(values.data(), static_cast<Index>(channels), frames);
  r.frame_period = period;
  r.channels.assign(names.begin() + (has_time ? 1 : 0), names.end());
  r.layout = options.layout;
  return r;
}

}  // namespace detail

/// @brief Parses CSV text into a recording.
///
/// The format, strictly:
/// - Line 1 is the header: comma-separated channel names, one per row of the recording, in
///   order. Names are non-empty and unique and contain no commas, double quotes or line
///   breaks, and no leading or trailing space or tab (quoting is not supported). A first
///   column named exactly `time` is the time column, not a channel.
/// - Every further line is one frame: as many comma-separated fields as the header has, each
///   a finite decimal number that fills its field (`std::from_chars`: no spaces, no `+`,
///   no `nan` or `inf`, in the range of a double).
/// - Lines end in `\n` or `\r\n` (mixed is fine); the last line ending is optional. Blank
///   lines are rejected. A leading UTF-8 byte order mark is skipped.
///
/// The frame period: `options.frame_period` if set; otherwise the time column's mean step
/// `(time[T−1] − time[0]) / (T − 1)`, except that times that are exactly `t·Δ` (`time[0]`
/// = 0, `time[t]` = `t × time[1]` in double arithmetic, as duet::to_csv() writes them) give
/// Δ itself, so a written recording reads back with the same period bit for bit. Times must
/// increase strictly and lie within `options.time_tolerance` periods of
/// `time[0] + t·period`. A file without a time column needs `options.frame_period`; so
/// does a file with a time column and one frame.
/// @param text the CSV text
/// @param source the name used for the text in messages (a file name, or `<memory>`)
/// @param options the frame period, the time tolerance and the layout
/// @return the recording: D×T frames (one column per line), the channel names of the
/// header, the frame period, `options.layout`
/// @throws duet::FormatError naming the source, the line and the column (1-based), the field
/// text and what was expected, for any violation
/// @throws duet::InvalidArgument if `options` are out of range
/// @par Complexity
/// O(text size), one pass.
/// @ingroup io
inline Recording parse_csv(std::string_view text, std::string_view source = "<memory>",
                           const CsvOptions& options = {}) {
  return detail::csv_parse(text, source, options, "parse_csv");
}

/// @brief Reads a CSV file into a recording (the format of duet::parse_csv()).
/// @param path the file
/// @param options the frame period, the time tolerance and the layout
/// @return the recording
/// @throws duet::FormatError naming the file, the line and the column, as duet::parse_csv()
/// @throws duet::InvalidArgument if the file cannot be read or `options` are out of range
/// @par Complexity
/// O(file size).
/// @ingroup io
inline Recording read_csv(const std::filesystem::path& path, const CsvOptions& options = {}) {
  constexpr const char* where = "read_csv";
  const std::string text = detail::read_text_file(path, where, "a CSV file");
  return detail::csv_parse(text, path.string(), options, where);
}

/// @brief Writes a recording as CSV text that duet::parse_csv() reads back bit for bit.
///
/// The header is `time` and the channel names; line t + 1 holds the time `t × frame_period`
/// and frame t. Every number is written in the shortest form that reads back as the same
/// double (`std::to_chars`), so frames and frame period survive exactly (`-0` stays `-0`);
/// the layout is not stored. Lines end in `\n`.
/// @param recording the recording; finite, non-empty, with a valid name for every channel
/// (see duet::parse_csv())
/// @return the CSV text
/// @throws duet::InvalidArgument if the recording is empty, holds NaN or Inf, has no or a
/// wrong number of channel names, a name CSV cannot hold, repeated names, or a bad period
/// @par Complexity
/// O(D·T).
/// @ingroup io
inline std::string to_csv(const Recording& recording) {
  constexpr const char* where = "to_csv";
  detail::require_recording(recording, where, "recording");
  detail::require(!recording.channels.empty(), where,
                  "recording has no channel names (expected one per row, ",
                  recording.dimension(), ")");
  std::set<std::string_view> seen;
  for (std::size_t c = 0; c < recording.channels.size(); ++c) {
    const std::string& name = recording.channels[c];
    const std::string problem = detail::csv_name_problem(name);
    detail::require(problem.empty(), where, "channel ", c, " name ", detail::quoted_field(name),
                    " ", problem,
                    " (expected a non-empty name without commas, quotes, line breaks or "
                    "surrounding spaces)");
    detail::require(seen.insert(name).second, where, "channel ", c, " repeats the name ",
                    detail::quoted_field(name), " (expected unique names)");
  }
  std::string out = "time";
  for (const std::string& name : recording.channels) out += "," + name;
  out += '\n';
  out.reserve(out.size() +
              static_cast<std::size_t>(recording.size() * (recording.dimension() + 1)) * 12);
  for (Index t = 0; t < recording.size(); ++t) {
    detail::append_shortest(out, static_cast<double>(t) * recording.frame_period);
    for (Index c = 0; c < recording.dimension(); ++c) {
      out += ',';
      detail::append_shortest(out, recording.frames(c, t));
    }
    out += '\n';
  }
  return out;
}

/// @brief Writes a recording to a CSV file (the text of duet::to_csv()).
/// @param recording the recording (as for duet::to_csv())
/// @param path the file, created or replaced
/// @throws duet::InvalidArgument if the recording cannot be written as CSV (see
/// duet::to_csv()) or the file cannot be written
/// @par Complexity
/// O(D·T).
/// @ingroup io
inline void write_csv(const Recording& recording, const std::filesystem::path& path) {
  constexpr const char* where = "write_csv";
  const std::string text = to_csv(recording);
  detail::write_text_file(path, text, where);
}

}  // namespace duet
