#pragma once

/// @file
/// @brief BVH motion files: the HIERARCHY of joints and the MOTION of their channels.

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
#include <initializer_list>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <system_error>
#include <utility>
#include <vector>

namespace duet {

/// @brief One channel of a BVH joint: a translation or a rotation (degrees) about an axis.
/// @ingroup io
enum class BvhChannel {
  Xposition,  ///< translation along x
  Yposition,  ///< translation along y
  Zposition,  ///< translation along z
  Xrotation,  ///< rotation about x, degrees
  Yrotation,  ///< rotation about y, degrees
  Zrotation,  ///< rotation about z, degrees
};

/// @brief The name of a channel as a BVH file spells it, e.g. `Xrotation`.
/// @param channel the channel
/// @return its name
/// @ingroup io
[[nodiscard]] constexpr std::string_view to_string(BvhChannel channel) noexcept {
  switch (channel) {
    case BvhChannel::Xposition: return "Xposition";
    case BvhChannel::Yposition: return "Yposition";
    case BvhChannel::Zposition: return "Zposition";
    case BvhChannel::Xrotation: return "Xrotation";
    case BvhChannel::Yrotation: return "Yrotation";
    case BvhChannel::Zrotation: return "Zrotation";
  }
  return "?";
}

/// @brief The channel a BVH file names `name` (case-sensitive), if it is one.
/// @param name a token such as `Zrotation`
/// @return the channel, or nothing for any other text
/// @ingroup io
[[nodiscard]] constexpr std::optional<BvhChannel> bvh_channel(std::string_view name) noexcept {
  for (BvhChannel c : {BvhChannel::Xposition, BvhChannel::Yposition, BvhChannel::Zposition,
                       BvhChannel::Xrotation, BvhChannel::Yrotation, BvhChannel::Zrotation})
    if (to_string(c) == name) return c;
  return std::nullopt;
}

/// @brief One joint of a BVH hierarchy (a `ROOT` or a `JOINT`).
/// @ingroup io
struct BvhJoint {
  std::string name;                        ///< unique, non-empty, no whitespace, not `{` or `}`
  Index parent = -1;                       ///< index of the parent joint; -1 for a root
  Eigen::Vector3d offset = Eigen::Vector3d::Zero();  ///< `OFFSET` from the parent
  std::vector<BvhChannel> channels;        ///< `CHANNELS`, in file order (at most 6, distinct)
  std::optional<Eigen::Vector3d> end_site;  ///< the `OFFSET` of its `End Site`, if it has one

  /// @param other the joint to compare with
  /// @return true when every field is equal
  [[nodiscard]] bool operator==(const BvhJoint& other) const {
    return name == other.name && parent == other.parent && offset == other.offset &&
           channels == other.channels && end_site.has_value() == other.end_site.has_value() &&
           (!end_site || *end_site == *other.end_site);
  }
};

/// @brief The skeleton of a BVH file: its joints in file order (depth first).
/// @ingroup io
struct BvhHierarchy {
  /// The joints in file order: every joint comes after its parent, and the order is the
  /// depth-first order of the nesting (each joint's children in index order).
  std::vector<BvhJoint> joints;

  /// @return the number of channels of all joints together, the rows of the motion
  [[nodiscard]] Index channel_count() const noexcept {
    std::size_t count = 0;
    for (const BvhJoint& joint : joints) count += joint.channels.size();
    return static_cast<Index>(count);
  }

  /// @return one name per channel in motion order, `Joint.Xrotation` etc.
  [[nodiscard]] std::vector<std::string> channel_names() const {
    std::vector<std::string> names;
    names.reserve(static_cast<std::size_t>(channel_count()));
    for (const BvhJoint& joint : joints)
      for (BvhChannel channel : joint.channels)
        names.push_back(joint.name + "." + std::string(to_string(channel)));
    return names;
  }

  /// @param name a joint name
  /// @return the index of the joint named `name`, or -1
  [[nodiscard]] Index find(std::string_view name) const noexcept {
    for (std::size_t j = 0; j < joints.size(); ++j)
      if (joints[j].name == name) return static_cast<Index>(j);
    return -1;
  }

  /// @param other the hierarchy to compare with
  /// @return true when the joints are equal, in order
  [[nodiscard]] bool operator==(const BvhHierarchy& other) const {
    return joints == other.joints;
  }
};

/// @brief A BVH file: its hierarchy and its motion.
/// @ingroup io
struct Bvh {
  BvhHierarchy hierarchy;  ///< the skeleton
  /// One row per channel, named as BvhHierarchy::channel_names(); one column per motion line;
  /// values as in the file (positions in file units, rotations in degrees); `frame_period` =
  /// `Frame Time`; ChannelLayout::Scalars.
  Recording motion;
};

namespace detail {

/// True for the characters that separate BVH tokens.
constexpr bool bvh_space(char c) noexcept { return c == ' ' || c == '\t' || c == '\r' || c == '\n'; }

/// Empty if `name` is a valid BVH joint name; otherwise what is wrong with it.
inline std::string bvh_name_problem(std::string_view name) {
  if (name.empty()) return "is empty";
  for (char c : name)
    if (bvh_space(c)) return "contains whitespace";
  if (name == "{" || name == "}") return "is a brace";
  return {};
}

/// A token of BVH text and where it starts.
struct BvhToken {
  std::string_view text;  ///< empty at the end of the text
  Index line = 0;         ///< 1-based line
  std::size_t column = 0;  ///< 1-based column
};

/// The strict BVH parser (see duet::parse_bvh()).
class BvhParser {
 public:
  BvhParser(std::string_view text, std::string_view source, const char* where)
      : text_(text), file_("'" + std::string(source) + "'"), where_(where) {}

  Bvh parse() {
    Bvh bvh;
    expect("HIERARCHY", "the first keyword HIERARCHY");
    parse_hierarchy(bvh.hierarchy);
    parse_motion(bvh);
    return bvh;
  }

 private:
  /// Throws FormatError "<where>: <file>: line L, column C: <parts>".
  template <class... Parts>
  [[noreturn]] void fail(const BvhToken& at, const Parts&... parts) const {
    throw FormatError(message(where_, ": ", file_, ": line ", at.line, ", column ", at.column,
                              ": ", parts...));
  }

  /// The next whitespace-separated token (empty at the end of the text).
  BvhToken next() {
    while (pos_ < text_.size() && bvh_space(text_[pos_])) {
      if (text_[pos_] == '\n') {
        ++line_;
        line_start_ = pos_ + 1;
      }
      ++pos_;
    }
    BvhToken token{{}, line_, pos_ - line_start_ + 1};
    const std::size_t start = pos_;
    while (pos_ < text_.size() && !bvh_space(text_[pos_])) ++pos_;
    token.text = text_.substr(start, pos_ - start);
    return token;
  }

  /// The text of a token for a message, or "the end of the file".
  static std::string shown(const BvhToken& token) {
    return token.text.empty() ? std::string("the end of the file") : quoted_field(token.text);
  }

  BvhToken expect(std::string_view keyword, const char* expected) {
    const BvhToken token = next();
    if (token.text != keyword) fail(token, "found ", shown(token), " (expected ", expected, ")");
    return token;
  }

  double number(const char* what) {
    const BvhToken token = next();
    const std::optional<double> value = finite_number(token.text);
    if (!value) fail(token, what, " is ", shown(token), " (expected a finite decimal number)");
    return *value;
  }

  Eigen::Vector3d offset(const std::string& owner) {
    expect("OFFSET", "OFFSET");
    Eigen::Vector3d v;
    const std::string what = "OFFSET of " + owner;
    for (Index i = 0; i < 3; ++i) v[i] = number(what.c_str());
    return v;
  }

  /// ROOT/JOINT <name> { OFFSET x y z CHANNELS n ... : the joint's head.
  void parse_joint_head(BvhHierarchy& h, const BvhToken& keyword, Index parent) {
    const BvhToken name = next();
    const std::string problem = bvh_name_problem(name.text);
    if (!problem.empty())
      fail(name, std::string(keyword.text), " is followed by ", shown(name),
           " (expected a joint name)");
    if (const auto it = names_.find(name.text); it != names_.end())
      fail(name, "joint name ", quoted_field(name.text), " was already used on line ", it->second,
           " (expected unique joint names)");
    names_.emplace(name.text, name.line);
    BvhJoint joint;
    joint.name = std::string(name.text);
    joint.parent = parent;
    expect("{", "'{' after the joint name");
    joint.offset = offset("joint " + quoted_field(name.text));
    const BvhToken channels = expect("CHANNELS", "CHANNELS after the OFFSET");
    const BvhToken count_token = next();
    int count = -1;
    {
      const char* last = count_token.text.data() + count_token.text.size();
      const auto [ptr, ec] = std::from_chars(count_token.text.data(), last, count);
      if (count_token.text.empty() || ec != std::errc() || ptr != last || count < 0 || count > 6)
        fail(count_token, "CHANNELS count is ", shown(count_token),
             " (expected a whole number from 0 to 6)");
    }
    for (int c = 0; c < count; ++c) {
      const BvhToken token = next();
      const std::optional<BvhChannel> channel = bvh_channel(token.text);
      if (!channel)
        fail(token, "CHANNELS ", count, " of joint ", quoted_field(name.text), " (line ",
             channels.line, ") lists ", c, " channels, then ", shown(token),
             " (expected ", count, " of Xposition, Yposition, Zposition, Xrotation, Yrotation, "
             "Zrotation)");
      for (BvhChannel seen : joint.channels)
        if (seen == *channel)
          fail(token, "channel ", quoted_field(token.text), " appears twice in joint ",
               quoted_field(name.text), " (expected distinct channels)");
      joint.channels.push_back(*channel);
    }
    // A channel name right after the list means the count is too small.
    const std::size_t pos = pos_;
    const Index line = line_;
    const std::size_t line_start = line_start_;
    const BvhToken after = next();
    if (bvh_channel(after.text))
      fail(after, "CHANNELS ", count, " of joint ", quoted_field(name.text), " (line ",
           channels.line, ") is followed by another channel ", quoted_field(after.text),
           " (expected exactly ", count, " channels)");
    pos_ = pos;
    line_ = line;
    line_start_ = line_start;
    open_.emplace_back(static_cast<Index>(h.joints.size()), keyword.line);
    h.joints.push_back(std::move(joint));
  }

  void parse_hierarchy(BvhHierarchy& h) {
    while (true) {
      const BvhToken token = next();
      if (open_.empty()) {
        if (token.text == "ROOT") {
          parse_joint_head(h, token, -1);
        } else if (token.text == "MOTION") {
          if (h.joints.empty()) fail(token, "MOTION before any ROOT (expected a ROOT joint)");
          return;
        } else if (token.text == "}") {
          fail(token, "'}' closes no joint (unbalanced braces)");
        } else {
          fail(token, "found ", shown(token), " (expected ROOT or MOTION)");
        }
        continue;
      }
      const Index joint = open_.back().first;
      if (token.text == "JOINT") {
        parse_joint_head(h, token, joint);
      } else if (token.text == "End") {
        expect("Site", "'Site' after 'End'");
        BvhJoint& owner = h.joints[static_cast<std::size_t>(joint)];
        if (owner.end_site)
          fail(token, "second End Site in joint ", quoted_field(owner.name),
               " (expected at most one)");
        expect("{", "'{' after End Site");
        const Eigen::Vector3d end = offset("the End Site of " + quoted_field(owner.name));
        expect("}", "'}' closing the End Site");
        h.joints[static_cast<std::size_t>(joint)].end_site = end;
      } else if (token.text == "}") {
        open_.pop_back();
      } else if (token.text.empty()) {
        fail(token, "joint ", quoted_field(h.joints[static_cast<std::size_t>(joint)].name),
             " opened on line ", open_.back().second,
             " is not closed (unbalanced braces; expected '}')");
      } else {
        fail(token, "found ", shown(token), " inside joint ",
             quoted_field(h.joints[static_cast<std::size_t>(joint)].name),
             " (expected JOINT, End Site or '}')");
      }
    }
  }

  void parse_motion(Bvh& bvh) {
    const BvhHierarchy& h = bvh.hierarchy;
    const Index channels = h.channel_count();
    const BvhToken frames_keyword = expect("Frames:", "'Frames:' after MOTION");
    const BvhToken frames_token = next();
    Index frames = -1;
    {
      const char* last = frames_token.text.data() + frames_token.text.size();
      const auto [ptr, ec] = std::from_chars(frames_token.text.data(), last, frames);
      if (frames_token.text.empty() || ec != std::errc() || ptr != last || frames < 0)
        fail(frames_token, "Frames: is ", shown(frames_token),
             " (expected a whole number of frames >= 0)");
    }
    expect("Frame", "'Frame Time:' after the frame count");
    expect("Time:", "'Frame Time:' after the frame count");
    const BvhToken time_token = next();
    const std::optional<double> frame_time = finite_number(time_token.text);
    if (!frame_time || !(*frame_time > 0.0))
      fail(time_token, "Frame Time: is ", shown(time_token),
           " (expected a finite period > 0 seconds)");
    if (channels == 0 && frames > 0)
      fail(frames_keyword, "the hierarchy has no channels but Frames: is ", frames,
           " (expected at least one channel)");

    // The rest of the Frame Time line must be blank; motion starts on the next line.
    while (pos_ < text_.size() && text_[pos_] != '\n') {
      if (!bvh_space(text_[pos_]))
        fail(BvhToken{{}, line_, pos_ - line_start_ + 1},
             "text after the Frame Time value (expected the end of the line)");
      ++pos_;
    }
    if (pos_ < text_.size()) {
      ++pos_;
      ++line_;
      line_start_ = pos_;
    }

    // A motion line of c values takes at least 2c bytes (digit + separator or line end),
    // the last line 2c - 1: refuse a count the text cannot hold before reserving for it.
    const std::size_t remaining = text_.size() - pos_;
    if (frames > 0) {
      const std::size_t room = (remaining + 1) / (2 * static_cast<std::size_t>(channels));
      if (static_cast<std::size_t>(frames) > room)
        fail(frames_token, "Frames: ", frames, " but only ", remaining,
             " bytes follow, room for at most ", room, " lines of ", channels,
             " values (expected the frame count the file holds)");
    }
    std::vector<double> values;
    values.reserve(static_cast<std::size_t>(frames) * static_cast<std::size_t>(channels));
    Index lines = 0;
    while (pos_ < text_.size()) {
      const std::size_t newline = text_.find('\n', pos_);
      const std::size_t end = newline == std::string_view::npos ? text_.size() : newline;
      const std::string_view row = text_.substr(pos_, end - pos_);
      const Index line = line_;
      Index count = 0;
      std::size_t i = 0;
      while (true) {
        while (i < row.size() && bvh_space(row[i])) ++i;
        if (i >= row.size()) break;
        const std::size_t start = i;
        while (i < row.size() && !bvh_space(row[i])) ++i;
        const BvhToken token{row.substr(start, i - start), line, start + 1};
        if (count == channels)
          fail(token, "motion line ", lines + 1, " has more than ", channels,
               " values (expected ", channels, ", the hierarchy's channel count)");
        if (lines == frames)
          fail(token, "motion line ", lines + 1, " is more than Frames: ", frames, " (line ",
               frames_keyword.line, ") says (expected ", frames, " motion lines)");
        const std::optional<double> value = finite_number(token.text);
        if (!value)
          fail(token, "value ", count + 1, " of motion line ", lines + 1, " is ",
               quoted_field(token.text), " (expected a finite decimal number)");
        values.push_back(*value);
        ++count;
      }
      if (count == 0) {
        // Blank lines may only end the file.
        for (std::size_t j = end; j < text_.size(); ++j)
          if (!bvh_space(text_[j]))
            fail(BvhToken{{}, line, 1}, "motion line ", lines + 1, " is blank (expected ",
                 channels, " values; blank lines may only end the file)");
        break;
      }
      if (count != channels)
        fail(BvhToken{{}, line, row.size() + 1}, "motion line ", lines + 1, " has ", count,
             " values (expected ", channels, ", the hierarchy's channel count)");
      ++lines;
      pos_ = newline == std::string_view::npos ? text_.size() : newline + 1;
      ++line_;
      line_start_ = pos_;
    }
    if (lines != frames)
      fail(frames_token, "Frames: ", frames, " but the file has ", lines,
           " motion lines (expected as many as Frames: says)");

    bvh.motion.frames = Eigen::Map<const Matrix>(values.data(), channels, frames);
    bvh.motion.frame_period = *frame_time;
    bvh.motion.channels = h.channel_names();
    bvh.motion.layout = ChannelLayout::Scalars;
  }

  std::string_view text_;
  std::string file_;
  const char* where_;
  std::size_t pos_ = 0;
  Index line_ = 1;
  std::size_t line_start_ = 0;
  std::vector<std::pair<Index, Index>> open_;  // (joint, line of its keyword), innermost last
  std::map<std::string_view, Index> names_;    // joint name -> line
};

/// Throws InvalidArgument unless `h` and `motion` can be written as BVH.
inline void bvh_require_writable(const BvhHierarchy& h, const Recording& motion,
                                 const char* where) {
  require(!h.joints.empty(), where, "hierarchy has no joints (expected at least a root)");
  std::map<std::string_view, std::size_t> names;
  for (std::size_t j = 0; j < h.joints.size(); ++j) {
    const BvhJoint& joint = h.joints[j];
    const std::string problem = bvh_name_problem(joint.name);
    require(problem.empty(), where, "joint ", j, " name ", quoted_field(joint.name), " ", problem,
            " (expected a non-empty name without whitespace)");
    const auto [it, fresh] = names.emplace(joint.name, j);
    require(fresh, where, "joint ", j, " repeats the name ", quoted_field(joint.name),
            " of joint ", it->second, " (expected unique names)");
    require(joint.parent >= -1 && joint.parent < static_cast<Index>(j), where, "joint ", j,
            " (", quoted_field(joint.name), ") has parent ", joint.parent,
            " (expected -1 for a root or an earlier joint's index, below ", j, ")");
    require(joint.offset.allFinite() && (!joint.end_site || joint.end_site->allFinite()), where,
            "joint ", j, " (", quoted_field(joint.name),
            ") has a non-finite offset (expected finite offsets)");
    require(joint.channels.size() <= 6, where, "joint ", j, " (", quoted_field(joint.name),
            ") has ", joint.channels.size(), " channels (expected at most 6)");
    for (std::size_t a = 0; a < joint.channels.size(); ++a) {
      require(bvh_channel(to_string(joint.channels[a])).has_value(), where, "joint ", j,
              " channel ", a, " is not a BvhChannel value");
      for (std::size_t b = 0; b < a; ++b)
        require(joint.channels[a] != joint.channels[b], where, "joint ", j, " (",
                quoted_field(joint.name), ") lists ", to_string(joint.channels[a]),
                " twice (expected distinct channels)");
    }
  }
  // The file's nesting gives the joints in depth-first order, children in index order; a
  // hierarchy in another order would read back reordered.
  std::vector<std::size_t> stack;
  for (std::size_t j = 0; j < h.joints.size(); ++j) {
    const Index parent = h.joints[j].parent;
    while (!stack.empty() && static_cast<Index>(stack.back()) != parent) stack.pop_back();
    require(parent == -1 ? stack.empty() : !stack.empty(), where, "joint ", j, " (",
            quoted_field(h.joints[j].name), ") follows a joint that is not its parent ", parent,
            " or a descendant of it (expected depth-first order)");
    stack.push_back(j);
  }
  const std::vector<std::string> names_expected = h.channel_names();
  require(motion.channels == names_expected, where, "motion has ", motion.channels.size(),
          " channel names that differ from the hierarchy's ", names_expected.size(),
          " (expected BvhHierarchy::channel_names(), in order)");
  require(motion.dimension() == h.channel_count(), where, "motion has ", motion.dimension(),
          " rows (expected ", h.channel_count(), ", one per channel)");
  require(std::isfinite(motion.frame_period) && motion.frame_period > 0.0, where,
          "motion has frame period ", motion.frame_period, " s (expected a positive number)");
  const Index bad = first_non_finite_column(motion.frames);
  require(bad < 0, where, "motion holds NaN or Inf in frame ", bad, " (expected finite values)");
}

}  // namespace detail

/// @brief Parses BVH text into its hierarchy and motion.
///
/// The grammar, strictly (tokens are separated by spaces, tabs and line ends; lines end in
/// `\n`, `\r\n` or a mix of both):
/// ```
/// HIERARCHY
/// ROOT <name> { OFFSET x y z  CHANNELS n <channel>×n  <children> }   (one or more ROOTs)
///   children: JOINT <name> { OFFSET x y z  CHANNELS n <channel>×n  <children> }
///             End Site { OFFSET x y z }                               (at most one per joint)
/// MOTION
/// Frames: <T>
/// Frame Time: <seconds>
/// <T lines of as many values as the joints have channels>
/// ```
/// Keywords are case-sensitive; channel names are `Xposition` … `Zrotation`, at most 6
/// distinct per joint; joint names are unique tokens. Numbers are finite and fill their
/// token (`std::from_chars`). Frame Time is > 0. A motion line holds exactly the hierarchy's
/// channel count of values; there are exactly `Frames:` lines; blank lines may only end
/// the file. A `Frames:` count bigger than the remaining text could hold is refused before
/// any memory is reserved for it.
/// @param text the BVH text
/// @param source the name used for the text in messages (a file name, or `<memory>`)
/// @return the hierarchy and the motion (channels named `Joint.Xrotation` etc., values as in
/// the file, frame period = Frame Time)
/// @throws duet::FormatError naming the source, the line and the column (1-based) and what
/// was expected: an unknown keyword, unbalanced braces, a CHANNELS count that disagrees with
/// the channels listed, a motion line with more or fewer values than the channel count,
/// `Frames:` disagreeing with the motion lines, a malformed or non-finite number, Frame Time
/// <= 0, a repeated joint name
/// @par Complexity
/// O(text size), one pass; nesting depth costs no stack.
/// @ingroup io
inline Bvh parse_bvh(std::string_view text, std::string_view source = "<memory>") {
  return detail::BvhParser(text, source, "parse_bvh").parse();
}

/// @brief Reads a BVH file (the format of duet::parse_bvh()).
/// @param path the file
/// @return the hierarchy and the motion
/// @throws duet::FormatError naming the file, the line and the column, as duet::parse_bvh()
/// @throws duet::InvalidArgument if the file cannot be read
/// @par Complexity
/// O(file size).
/// @ingroup io
inline Bvh read_bvh(const std::filesystem::path& path) {
  constexpr const char* where = "read_bvh";
  const std::string text = detail::read_text_file(path, where, "a BVH file");
  return detail::BvhParser(text, path.string(), where).parse();
}

/// @brief Writes a hierarchy and its motion as BVH text that Blender opens.
///
/// Tab-indented `HIERARCHY` with `ROOT`, `JOINT` and `End Site` blocks, then `MOTION`,
/// `Frames:`, `Frame Time:` and one line per frame; lines end in `\n`. Every number is
/// written in the shortest form that reads back as the same double (`std::to_chars`), so
/// duet::parse_bvh() of the text returns the same hierarchy and motion bit for bit, and a
/// value read from a file is written with no more digits than it needs (`6.2950` is
/// written `6.295`, `-0.0000` as `-0`).
/// @param hierarchy the skeleton: unique joint names without whitespace, parents before
/// children in depth-first order, finite offsets, at most 6 distinct channels per joint
/// @param motion the frames: channels equal to `hierarchy.channel_names()` in order, finite
/// values, a positive frame period (written as Frame Time); any number of frames
/// @return the BVH text
/// @throws duet::InvalidArgument if the hierarchy is malformed or the motion does not match it
/// @par Complexity
/// O(joints + channels·frames).
/// @ingroup io
inline std::string to_bvh(const BvhHierarchy& hierarchy, const Recording& motion) {
  detail::bvh_require_writable(hierarchy, motion, "to_bvh");
  const std::vector<BvhJoint>& joints = hierarchy.joints;
  std::string out = "HIERARCHY\n";
  const auto indent = [&](std::size_t depth) { out.append(depth, '\t'); };
  const auto vector3 = [&](const Eigen::Vector3d& v) {
    for (Index i = 0; i < 3; ++i) {
      out += ' ';
      detail::append_shortest(out, v[i]);
    }
    out += '\n';
  };
  // Depth-first order is file order, so a stack of open joints closes each block in time.
  std::vector<std::size_t> open;
  const auto close = [&]() {
    const BvhJoint& joint = joints[open.back()];
    const std::size_t depth = open.size();
    if (joint.end_site) {
      indent(depth);
      out += "End Site\n";
      indent(depth);
      out += "{\n";
      indent(depth + 1);
      out += "OFFSET";
      vector3(*joint.end_site);
      indent(depth);
      out += "}\n";
    }
    open.pop_back();
    indent(open.size());
    out += "}\n";
  };
  for (std::size_t j = 0; j < joints.size(); ++j) {
    const BvhJoint& joint = joints[j];
    while (!open.empty() && static_cast<Index>(open.back()) != joint.parent) close();
    const std::size_t depth = open.size();
    indent(depth);
    out += joint.parent < 0 ? "ROOT " : "JOINT ";
    out += joint.name;
    out += '\n';
    indent(depth);
    out += "{\n";
    indent(depth + 1);
    out += "OFFSET";
    vector3(joint.offset);
    indent(depth + 1);
    out += "CHANNELS " + std::to_string(joint.channels.size());
    for (BvhChannel channel : joint.channels) {
      out += ' ';
      out += to_string(channel);
    }
    out += '\n';
    open.push_back(j);
  }
  while (!open.empty()) close();
  out += "MOTION\nFrames: " + std::to_string(motion.size()) + "\nFrame Time: ";
  detail::append_shortest(out, motion.frame_period);
  out += '\n';
  for (Index t = 0; t < motion.size(); ++t) {
    for (Index c = 0; c < motion.dimension(); ++c) {
      if (c > 0) out += ' ';
      detail::append_shortest(out, motion.frames(c, t));
    }
    out += '\n';
  }
  return out;
}

/// @brief Writes a hierarchy and its motion to a BVH file (the text of duet::to_bvh()).
/// @param hierarchy the skeleton (as for duet::to_bvh())
/// @param motion the frames (as for duet::to_bvh())
/// @param path the file, created or replaced
/// @throws duet::InvalidArgument if the hierarchy or motion cannot be written (see
/// duet::to_bvh()) or the file cannot be written
/// @par Complexity
/// O(joints + channels·frames).
/// @ingroup io
inline void write_bvh(const BvhHierarchy& hierarchy, const Recording& motion,
                      const std::filesystem::path& path) {
  constexpr const char* where = "write_bvh";
  const std::string text = to_bvh(hierarchy, motion);
  detail::write_text_file(path, text, where);
}

/// @brief Writes a BVH file back (duet::write_bvh() of its hierarchy and motion).
/// @param bvh the hierarchy and motion
/// @param path the file, created or replaced
/// @throws duet::InvalidArgument as duet::write_bvh()
/// @ingroup io
inline void write_bvh(const Bvh& bvh, const std::filesystem::path& path) {
  write_bvh(bvh.hierarchy, bvh.motion, path);
}

}  // namespace duet
