#pragma once

/// @file
/// @brief Reader of the HHI two-person recordings (Bütepage et al., "data4"): one file, one
/// synchronised pair of files, and the catalogue of a data4 folder.

#include <duet/core/error.hpp>
#include <duet/core/recording.hpp>
#include <duet/core/types.hpp>
#include <duet/io/detail/text.hpp>

#include <Eigen/Core>

#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <cstddef>
#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <system_error>
#include <tuple>
#include <utility>
#include <vector>

namespace duet {

/// @defgroup io Input and output
/// @brief Reading and writing recordings: HHI text, CSV and BVH files.

/// @brief What the HHI reader does with an incomplete last line.
/// @ingroup io
enum class HhiTruncated {
  Error,  ///< throw duet::FormatError naming the file and the line (the default)
  Drop,   ///< drop the incomplete last line and report it (HhiFile::dropped_lines)
};

/// @brief Which person of an HHI recording is the user; the other is the responder.
/// @ingroup io
enum class HhiDirection {
  User1ToUser2,  ///< the `user_1` file is the user, `user_2` the responder
  User2ToUser1,  ///< the `user_2` file is the user, `user_1` the responder
};

/// @brief Settings of the HHI reader; the defaults are strict.
/// @ingroup io
struct HhiReadOptions {
  HhiTruncated truncated = HhiTruncated::Error;  ///< what to do with an incomplete last line
};

/// @brief The eight joints of an HHI skeleton, in file order.
///
/// The order is **inferred** from geometry and behaviour (the data names no joints; see
/// @ref page_hhi): joint 0 is the torso, 1 the head, 2/4/6 one arm's shoulder, elbow and
/// hand, 3/5/7 the other's, and the 2-4-6 chain is most likely the right arm.
/// @ingroup io
inline constexpr std::array<std::string_view, 8> hhi_joints = {
    "torso",       "head",       "right_shoulder", "left_shoulder",
    "right_elbow", "left_elbow", "right_hand",     "left_hand"};

/// @brief The 24 channel names of an HHI recording: `torso.x, torso.y, torso.z, head.x, …,
/// left_hand.z`, joint-major as in the file (joint order inferred, see duet::hhi_joints).
/// @return the channel names, in frame order
/// @ingroup io
inline std::vector<std::string> hhi_channels() {
  std::vector<std::string> names;
  names.reserve(3 * hhi_joints.size());
  for (std::string_view joint : hhi_joints)
    for (const char* axis : {".x", ".y", ".z"}) names.push_back(std::string(joint) + axis);
  return names;
}

/// @brief One HHI file: a duet::Recording plus what the file says beyond it.
///
/// It *is* a Recording (24 channels from duet::hhi_channels(), ChannelLayout::XyzTriples,
/// millimetres, one column per frame, `frame_period` = the mean of the file's time steps),
/// so `Recording r = read_hhi_file(path);` keeps just that.
/// @ingroup io
struct HhiFile : Recording {
  Vector time_steps;        ///< field 1 of every kept line: seconds since the previous frame
  Index dropped_lines = 0;  ///< lines of the file not in `frames` (only with HhiTruncated::Drop)
};

/// @brief Both people of one HHI recording, synchronised line by line.
///
/// It *is* a duet::Demonstration (so `Demonstration d = read_hhi(a, b);` keeps just that);
/// both recordings are as in duet::HhiFile and share `time_steps`.
/// @ingroup io
struct HhiDemonstration : Demonstration {
  Vector time_steps;                  ///< the common field 1 of the kept lines, in seconds
  Index user_dropped_lines = 0;       ///< lines of the user's file not kept
  Index responder_dropped_lines = 0;  ///< lines of the responder's file not kept
};

/// @brief One recording of an HHI data4 folder: its two files and its annotation.
/// @ingroup io
struct HhiRecording {
  std::string interaction;       ///< folder name: `waving`, `shaking`, `rocket` or `parachute`
  int pair = 0;                  ///< pair number P of `pair_<P>_rec_<R>_user_<U>.txt`
  int recording = 0;             ///< recording number R
  std::filesystem::path user_1;  ///< the file of person 1 (`…_user_1.txt`)
  std::filesystem::path user_2;  ///< the file of person 2 (`…_user_2.txt`)
  /// `[start, stop)` frame span of the interaction from annotation.txt, if annotated
  std::optional<std::pair<Index, Index>> annotation;
  /// annotation.txt's last field: 0 or 1 (the source reader makes `user_1` "actor one" when
  /// it is 0, `user_2` when 1; that it names who initiates is inferred), if annotated
  std::optional<int> leader;

  /// @return a short name for messages, e.g. `shaking/pair_0_rec_1`.
  [[nodiscard]] std::string name() const {
    return interaction + "/pair_" + std::to_string(pair) + "_rec_" + std::to_string(recording);
  }
};

namespace detail {

/// The fields of an HHI line: Δt, the joint count 8, 8 joints × (x, y, z).
inline constexpr Index hhi_fields = 26;
/// Channels of one HHI frame.
inline constexpr Index hhi_channel_count = 24;

/// One HHI file, parsed.
struct HhiParsed {
  Matrix frames;                       ///< 24×T
  Vector time_steps;                   ///< T
  std::vector<std::string> time_text;  ///< field 1 of every kept line, as written
  Index lines = 0;                     ///< lines in the file, including a dropped one
};

/// Parses one HHI file strictly (see read_hhi_file()).
inline HhiParsed parse_hhi(const std::filesystem::path& path, const HhiReadOptions& options,
                           const char* where) {
  const std::string text = read_text_file(path, where, "an HHI text file");
  const std::string file = "'" + path.string() + "'";
  std::vector<double> values;
  std::vector<double> steps;
  HhiParsed parsed;
  std::array<std::string_view, hhi_fields> fields{};
  std::array<std::size_t, hhi_fields> columns{};
  std::size_t pos = 0;
  Index line = 0;
  while (pos < text.size()) {
    ++line;
    const std::size_t newline = text.find('\n', pos);
    const bool terminated = newline != std::string::npos;
    const std::size_t end = terminated ? newline : text.size();
    const std::string_view row(text.data() + pos, end - pos);
    const std::size_t next = terminated ? newline + 1 : text.size();
    const bool last = next >= text.size();
    pos = next;

    // Split on single spaces; an empty row has no fields, "a  b" has an empty one.
    Index count = 0;
    if (!row.empty()) {
      std::size_t start = 0;
      while (true) {
        const std::size_t space = row.find(' ', start);
        const std::size_t stop = space == std::string_view::npos ? row.size() : space;
        if (count < hhi_fields) {
          fields[static_cast<std::size_t>(count)] = row.substr(start, stop - start);
          columns[static_cast<std::size_t>(count)] = start + 1;
        }
        ++count;
        if (space == std::string_view::npos) break;
        start = space + 1;
      }
    }

    if (last && count <= hhi_fields && (!terminated || count < hhi_fields)) {
      if (options.truncated == HhiTruncated::Drop) break;
      throw FormatError(
          message(where, ": ", file, ": line ", line, " is truncated (", count, " of ", hhi_fields,
                  " fields", terminated ? "" : ", no final newline",
                  "; expected a complete last line ending in '\\n', or HhiReadOptions::truncated = "
                  "HhiTruncated::Drop to drop it)"));
    }
    require<FormatError>(count == hhi_fields, where, file, ": line ", line, " has ", count,
                         " fields (expected ", hhi_fields,
                         " separated by single spaces: time step, joint count 8, 8 joints "
                         "× x y z)");

    for (std::size_t f = 0; f < static_cast<std::size_t>(hhi_fields); ++f) {
      const std::string_view field = fields[f];
      const char* first = field.data();
      const char* last_char = field.data() + field.size();
      if (f == 1) {
        int joints = 0;
        const auto [ptr, ec] = std::from_chars(first, last_char, joints);
        require<FormatError>(!field.empty() && ec == std::errc() && ptr == last_char && joints == 8,
                             where, file, ": line ", line, ", field 2 (column ", columns[f],
                             ") is ", quoted_field(field), " (expected the joint count 8)");
        continue;
      }
      double value = 0.0;
      const auto [ptr, ec] = std::from_chars(first, last_char, value);
      require<FormatError>(
          !field.empty() && ec == std::errc() && ptr == last_char && std::isfinite(value), where,
          file, ": line ", line, ", field ", f + 1, " (column ", columns[f], ") is ",
          quoted_field(field), " (expected a finite decimal number)");
      if (f == 0) {
        require<FormatError>(value > 0.0, where, file, ": line ", line, ", field 1 (column 1) is ",
                             quoted_field(field), " (expected a time step > 0 seconds)");
        steps.push_back(value);
        parsed.time_text.emplace_back(field);
      } else {
        values.push_back(value);
      }
    }
  }
  parsed.lines = line;
  const Index frames = static_cast<Index>(steps.size());
  require<FormatError>(frames > 0, where, file, " has no complete frames (", line,
                       " lines; expected at least one line of ", hhi_fields, " fields)");
  // Line-major j0x j0y j0z j1x … is exactly the column-major order of a 24×T matrix: the
  // transpose happens on load, for free.
  parsed.frames = Eigen::Map<const Matrix>(values.data(), hhi_channel_count, frames);
  parsed.time_steps = Eigen::Map<const Vector>(steps.data(), frames);
  return parsed;
}

/// The Recording of the first `frames` frames of a parsed file.
inline Recording hhi_recording(const HhiParsed& parsed, Index frames) {
  Recording r;
  r.frames = parsed.frames.leftCols(frames);
  r.frame_period = parsed.time_steps.head(frames).mean();
  r.channels = hhi_channels();
  r.layout = ChannelLayout::XyzTriples;
  return r;
}

/// Parses a non-negative decimal integer that fills `text`; nullopt otherwise.
template <class Int>
std::optional<Int> parse_whole(std::string_view text) {
  Int value{};
  const auto [ptr, ec] = std::from_chars(text.data(), text.data() + text.size(), value);
  if (text.empty() || ec != std::errc() || ptr != text.data() + text.size() || value < 0)
    return std::nullopt;
  return value;
}

/// Parses "pair_<P>_rec_<R>_user_<U>.txt" into (P, R, U); nullopt if the name differs.
inline std::optional<std::array<int, 3>> parse_hhi_name(std::string_view name) {
  constexpr std::string_view parts[] = {"pair_", "_rec_", "_user_", ".txt"};
  std::array<int, 3> numbers{};
  for (std::size_t i = 0; i < 3; ++i) {
    if (name.substr(0, parts[i].size()) != parts[i]) return std::nullopt;
    name.remove_prefix(parts[i].size());
    const std::size_t digits = name.find_first_not_of("0123456789");
    if (digits == 0 || digits == std::string_view::npos) return std::nullopt;
    const std::optional<int> number = parse_whole<int>(name.substr(0, digits));
    if (!number) return std::nullopt;
    numbers[i] = *number;
    name.remove_prefix(digits);
  }
  if (name != parts[3]) return std::nullopt;
  return numbers;
}

}  // namespace detail

/// @brief Reads one person's HHI file.
///
/// Every line must hold exactly 26 fields separated by single spaces and end in `'\n'`:
/// field 1 the time since the previous frame (finite, > 0 s), field 2 the joint count
/// (exactly `8`), fields 3–26 the 8 joints' x, y, z in millimetres, joint-major. Numbers are
/// parsed with `std::from_chars` and must fill their field. An incomplete last line (fewer
/// than 26 fields, or no final `'\n'`) is an error unless `options.truncated` is
/// HhiTruncated::Drop, which drops it and counts it in HhiFile::dropped_lines.
/// @param path the `pair_<P>_rec_<R>_user_<U>.txt` file
/// @param options what to do with a truncated last line
/// @return the recording (24×T, frame period = mean time step), the time steps, and the
/// number of dropped lines
/// @throws duet::FormatError naming the file, the line and the field (with its column) for
/// any violation, or the truncated line
/// @throws duet::InvalidArgument if the file cannot be read
/// @par Complexity
/// O(file size); one pass over the bytes.
/// @ingroup io
inline HhiFile read_hhi_file(const std::filesystem::path& path,
                             const HhiReadOptions& options = {}) {
  const detail::HhiParsed parsed = detail::parse_hhi(path, options, "read_hhi_file");
  HhiFile result;
  static_cast<Recording&>(result) = detail::hhi_recording(parsed, parsed.frames.cols());
  result.time_steps = parsed.time_steps;
  result.dropped_lines = parsed.lines - parsed.frames.cols();
  return result;
}

/// @brief Reads the two synchronised files of one HHI recording as a demonstration.
///
/// Each file is read as by read_hhi_file(). The two must have the same frame count and a
/// byte-identical field 1 (time step) on every line, since line t of both files is the same
/// instant. With HhiTruncated::Drop, when a file had a truncated last line and the complete
/// frame counts differ, both are cut to the shorter count (the README's truncated pair,
/// 44 and 45 complete frames, gives 44), and the cut lines are counted as dropped.
/// @param user_file the file of the person the model observes
/// @param responder_file the file of the person the model learns to be
/// @param options what to do with a truncated last line
/// @return the demonstration, its common time steps and the dropped line counts
/// @throws duet::FormatError for a malformed file (as read_hhi_file()), different frame
/// counts, or the first line whose time steps differ, naming both files
/// @throws duet::InvalidArgument if a file cannot be read
/// @ingroup io
inline HhiDemonstration read_hhi(const std::filesystem::path& user_file,
                                 const std::filesystem::path& responder_file,
                                 const HhiReadOptions& options = {}) {
  constexpr const char* where = "read_hhi";
  const detail::HhiParsed user = detail::parse_hhi(user_file, options, where);
  const detail::HhiParsed responder = detail::parse_hhi(responder_file, options, where);
  const Index user_frames = user.frames.cols();
  const Index responder_frames = responder.frames.cols();
  const bool dropped_some = user.lines > user_frames || responder.lines > responder_frames;
  const bool trim = options.truncated == HhiTruncated::Drop && dropped_some;
  detail::require<FormatError>(
      user_frames == responder_frames || trim, where, "'", user_file.string(), "' has ",
      user_frames, " frames and '", responder_file.string(), "' has ", responder_frames,
      " (expected the same count: the two people of a recording are synchronised line by "
      "line)");
  const Index frames = std::min(user_frames, responder_frames);
  for (Index t = 0; t < frames; ++t) {
    const std::string& a = user.time_text[static_cast<std::size_t>(t)];
    const std::string& b = responder.time_text[static_cast<std::size_t>(t)];
    detail::require<FormatError>(a == b, where, "'", user_file.string(), "' and '",
                                 responder_file.string(), "' differ on line ", t + 1,
                                 " in field 1, the time step (", detail::quoted_field(a), " vs ",
                                 detail::quoted_field(b), "; expected byte-identical time steps)");
  }
  HhiDemonstration result;
  result.user = detail::hhi_recording(user, frames);
  result.responder = detail::hhi_recording(responder, frames);
  result.time_steps = user.time_steps.head(frames);
  result.user_dropped_lines = user.lines - frames;
  result.responder_dropped_lines = responder.lines - frames;
  return result;
}

/// @brief Reads one catalogued HHI recording with the chosen person as the user.
/// @param recording an entry of hhi_catalogue()
/// @param direction which person is the user
/// @param options what to do with a truncated last line
/// @return the demonstration, as read_hhi(user_file, responder_file, options)
/// @throws duet::FormatError as read_hhi()
/// @throws duet::InvalidArgument if a file cannot be read
/// @ingroup io
inline HhiDemonstration read_hhi(const HhiRecording& recording,
                                 HhiDirection direction = HhiDirection::User1ToUser2,
                                 const HhiReadOptions& options = {}) {
  if (direction == HhiDirection::User1ToUser2)
    return read_hhi(recording.user_1, recording.user_2, options);
  return read_hhi(recording.user_2, recording.user_1, options);
}

/// @brief Lists the recordings of an HHI `data4` folder, sorted by (interaction, pair,
/// recording).
///
/// Every subfolder is an interaction; in it, each `pair_<P>_rec_<R>_user_1.txt` must have
/// its `…_user_2.txt` partner and vice versa. Other files are ignored. If the folder holds
/// `annotation.txt`, its lines `<a> <P> <R> <start> <stop> <leader>` (a: w = waving,
/// s = shaking, r = rocket, p = parachute; 0 ≤ start ≤ stop; leader 0 or 1) set the
/// entries' annotation and leader; lines for recordings not present are ignored, so a
/// partial copy of the data still works. The files themselves are not read (so `stop` is
/// not checked against the frame count).
/// @param data4_folder the folder holding `annotation.txt` and the interaction folders
/// @return the recordings, sorted by interaction name, then pair, then recording
/// @throws duet::InvalidArgument if the folder does not exist, cannot be listed or holds no
/// recordings
/// @throws duet::FormatError for a file without its partner, or a malformed or repeated
/// annotation line (naming the line)
/// @ingroup io
inline std::vector<HhiRecording> hhi_catalogue(const std::filesystem::path& data4_folder) {
  constexpr const char* where = "hhi_catalogue";
  namespace fs = std::filesystem;
  std::error_code ec;
  detail::require(fs::is_directory(data4_folder, ec), where, "'", data4_folder.string(),
                  "' is not a folder (expected the HHI data4 folder)");
  using Key = std::tuple<std::string, int, int>;
  std::map<Key, HhiRecording> found;
  try {
    std::vector<fs::path> interactions;
    for (const fs::directory_entry& entry : fs::directory_iterator(data4_folder))
      if (entry.is_directory()) interactions.push_back(entry.path());
    for (const fs::path& folder : interactions) {
      const std::string interaction = folder.filename().string();
      for (const fs::directory_entry& entry : fs::directory_iterator(folder)) {
        if (!entry.is_regular_file()) continue;
        const std::optional<std::array<int, 3>> name =
            detail::parse_hhi_name(entry.path().filename().string());
        if (!name || ((*name)[2] != 1 && (*name)[2] != 2)) continue;
        HhiRecording& r = found[Key{interaction, (*name)[0], (*name)[1]}];
        r.interaction = interaction;
        r.pair = (*name)[0];
        r.recording = (*name)[1];
        ((*name)[2] == 1 ? r.user_1 : r.user_2) = entry.path();
      }
    }
  } catch (const fs::filesystem_error& e) {
    throw InvalidArgument(
        detail::message(where, ": cannot list '", data4_folder.string(), "': ", e.what()));
  }
  detail::require(!found.empty(), where, "'", data4_folder.string(),
                  "' holds no recordings (expected <interaction>/pair_<P>_rec_<R>_user_<U>.txt "
                  "files)");
  for (const auto& [key, r] : found) {
    const fs::path& present = r.user_1.empty() ? r.user_2 : r.user_1;
    detail::require<FormatError>(
        !r.user_1.empty() && !r.user_2.empty(), where, "'", present.string(),
        "' has no partner (expected both _user_1.txt and _user_2.txt of ", r.name(), ")");
  }

  const fs::path annotation_file = data4_folder / "annotation.txt";
  if (fs::exists(annotation_file, ec)) {
    const std::string text = detail::read_text_file(annotation_file, where, "an HHI annotation file");
    const std::string file = "'" + annotation_file.string() + "'";
    std::size_t pos = 0;
    Index line = 0;
    while (pos < text.size()) {
      ++line;
      const std::size_t newline = text.find('\n', pos);
      const std::size_t end = newline == std::string::npos ? text.size() : newline;
      const std::string_view row(text.data() + pos, end - pos);
      pos = newline == std::string::npos ? text.size() : newline + 1;
      std::vector<std::string_view> fields;
      for (std::size_t start = 0; start <= row.size();) {
        const std::size_t space = std::min(row.find(' ', start), row.size());
        fields.push_back(row.substr(start, space - start));
        start = space + 1;
      }
      detail::require<FormatError>(fields.size() == 6, where, file, ": line ", line, " has ",
                                   fields.size(),
                                   " fields (expected 6: <a> <P> <R> <start> <stop> <leader>)");
      static constexpr std::pair<std::string_view, std::string_view> letters[] = {
          {"w", "waving"}, {"s", "shaking"}, {"r", "rocket"}, {"p", "parachute"}};
      const auto letter = std::find_if(std::begin(letters), std::end(letters),
                                       [&](const auto& l) { return l.first == fields[0]; });
      detail::require<FormatError>(letter != std::end(letters), where, file, ": line ", line,
                                   ", field 1 is ", detail::quoted_field(fields[0]),
                                   " (expected w, s, r or p)");
      const std::optional<int> pair = detail::parse_whole<int>(fields[1]);
      const std::optional<int> rec = detail::parse_whole<int>(fields[2]);
      const std::optional<Index> start = detail::parse_whole<Index>(fields[3]);
      const std::optional<Index> stop = detail::parse_whole<Index>(fields[4]);
      const std::optional<int> leader = detail::parse_whole<int>(fields[5]);
      const std::optional<int> numbers[] = {pair, rec};
      for (std::size_t i = 0; i < 2; ++i)
        detail::require<FormatError>(numbers[i].has_value(), where, file, ": line ", line,
                                     ", field ", i + 2, " is ", detail::quoted_field(fields[i + 1]),
                                     " (expected a whole number >= 0)");
      detail::require<FormatError>(start && stop && *start <= *stop, where, file, ": line ", line,
                                   ", fields 4-5 are ", detail::quoted_field(fields[3]), " ",
                                   detail::quoted_field(fields[4]),
                                   " (expected whole frame indices 0 <= start <= stop)");
      detail::require<FormatError>(leader && *leader <= 1, where, file, ": line ", line,
                                   ", field 6 is ", detail::quoted_field(fields[5]),
                                   " (expected the leader 0 or 1)");
      const auto it = found.find(Key{std::string(letter->second), *pair, *rec});
      if (it == found.end()) continue;
      detail::require<FormatError>(!it->second.annotation.has_value(), where, file, ": line ", line,
                                   " annotates ", it->second.name(),
                                   " again (expected one line per recording)");
      it->second.annotation = std::pair<Index, Index>{*start, *stop};
      it->second.leader = *leader;
    }
  }

  std::vector<HhiRecording> result;
  result.reserve(found.size());
  for (auto& entry : found) result.push_back(std::move(entry.second));
  return result;
}

}  // namespace duet
