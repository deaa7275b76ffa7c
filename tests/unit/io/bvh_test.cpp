// The BVH reader and writer on small hand-written files and on the two real CMU files of
// ../shared/data/cmu (read from DUET_DATA; see tests/support/reference_data.hpp), whose
// facts (31 joints, 7 End Sites, 96 channels, 406 frames, Frame Time .0083333, line
// endings, the 19_04 dropout) come from ../shared/data/cmu/README.md.

#include <duet/io/bvh.hpp>

#include <support/reference_data.hpp>
#include <support/support.hpp>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <initializer_list>
#include <iterator>
#include <string>
#include <string_view>
#include <vector>

namespace bvh_test {
namespace {

namespace fs = std::filesystem;
using duet::BvhChannel;
using duet::FormatError;
using duet::Index;

std::string slurp(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

// The lines of `text` without their '\n' and '\r'.
std::vector<std::string> lines_of(const std::string& text) {
  std::vector<std::string> lines;
  std::size_t pos = 0;
  while (pos < text.size()) {
    std::size_t end = text.find('\n', pos);
    if (end == std::string::npos) end = text.size();
    std::string line = text.substr(pos, end - pos);
    if (!line.empty() && line.back() == '\r') line.pop_back();
    lines.push_back(line);
    pos = end + 1;
  }
  return lines;
}

std::vector<std::string> tokens_of(const std::string& line) {
  std::vector<std::string> tokens;
  std::size_t pos = 0;
  while ((pos = line.find_first_not_of(" \t", pos)) != std::string::npos) {
    const std::size_t end = std::min(line.find_first_of(" \t", pos), line.size());
    tokens.push_back(line.substr(pos, end - pos));
    pos = end;
  }
  return tokens;
}

double parse(const std::string& token) {
  double v = 0.0;
  std::from_chars(token.data(), token.data() + token.size(), v);
  return v;
}

// Bit-for-bit equality, so -0 and 0 differ.
bool same_bits(const duet::Matrix& a, const duet::Matrix& b) {
  return a.rows() == b.rows() && a.cols() == b.cols() &&
         std::memcmp(a.data(), b.data(), sizeof(double) * static_cast<std::size_t>(a.size())) ==
             0;
}

// A small file in the style of the CMU files: mixed line endings, a trailing space, a brace
// on the name line, an End Site, CHANNELS 0, tabs and runs of spaces, a final blank line.
const std::string small =
    "HIERARCHY\r\n"
    "ROOT Hips\n"
    "{\r\n"
    "\tOFFSET 0 0 0\r\n"
    "\tCHANNELS 6 Xposition Yposition Zposition Zrotation Yrotation Xrotation \r\n"
    "\tJOINT Spine {\r\n"
    "\t\tOFFSET 0.5 -1.25 2\r\n"
    "\t\tCHANNELS 3 Zrotation Xrotation Yrotation\r\n"
    "\t\tEnd Site\r\n"
    "\t\t{\r\n"
    "\t\t\tOFFSET 0 -0.00000 1.02054\r\n"
    "\t\t}\r\n"
    "\t}\r\n"
    "\tJOINT Leg\r\n"
    "\t{\r\n"
    "\t\tOFFSET 1 2 3\r\n"
    "\t\tCHANNELS 0\r\n"
    "\t}\r\n"
    "}\r\n"
    "MOTION\r\n"
    "Frames: 2\n"
    "Frame Time: .0083333\n"
    "1 2 3 4 5 6 7 8 9\n"
    "  -0.0000\t1.5e2  3 4 5 6 7 8 -9.25  \r\n"
    "\r\n";

TEST(BvhTest, ParsesAHandWrittenFile) {
  const duet::Bvh bvh = duet::parse_bvh(small, "small.bvh");
  const auto& joints = bvh.hierarchy.joints;
  ASSERT_EQ(joints.size(), 3u);
  EXPECT_EQ(joints[0].name, "Hips");
  EXPECT_EQ(joints[0].parent, -1);
  EXPECT_EQ(joints[0].offset, Eigen::Vector3d(0, 0, 0));
  EXPECT_EQ(joints[0].channels,
            (std::vector<BvhChannel>{BvhChannel::Xposition, BvhChannel::Yposition,
                                     BvhChannel::Zposition, BvhChannel::Zrotation,
                                     BvhChannel::Yrotation, BvhChannel::Xrotation}));
  EXPECT_FALSE(joints[0].end_site.has_value());
  EXPECT_EQ(joints[1].name, "Spine");
  EXPECT_EQ(joints[1].parent, 0);
  EXPECT_EQ(joints[1].offset, Eigen::Vector3d(0.5, -1.25, 2));
  ASSERT_TRUE(joints[1].end_site.has_value());
  EXPECT_EQ(*joints[1].end_site, Eigen::Vector3d(0, 0, 1.02054));
  EXPECT_TRUE(std::signbit((*joints[1].end_site)[1]));  // "-0.00000" is -0
  EXPECT_EQ(joints[2].name, "Leg");
  EXPECT_EQ(joints[2].parent, 0);
  EXPECT_TRUE(joints[2].channels.empty());
  EXPECT_EQ(bvh.hierarchy.channel_count(), 9);
  EXPECT_EQ(bvh.hierarchy.find("Leg"), 2);
  EXPECT_EQ(bvh.hierarchy.find("Arm"), -1);
  const std::vector<std::string> names = {
      "Hips.Xposition", "Hips.Yposition", "Hips.Zposition", "Hips.Zrotation", "Hips.Yrotation",
      "Hips.Xrotation", "Spine.Zrotation", "Spine.Xrotation", "Spine.Yrotation"};
  EXPECT_EQ(bvh.hierarchy.channel_names(), names);
  EXPECT_EQ(bvh.motion.channels, names);
  EXPECT_EQ(bvh.motion.layout, duet::ChannelLayout::Scalars);
  EXPECT_EQ(bvh.motion.frame_period, 0.0083333);  // from_chars rounds as the literal does
  duet::Matrix expected(9, 2);
  expected.col(0) << 1, 2, 3, 4, 5, 6, 7, 8, 9;
  expected.col(1) << -0.0, 150, 3, 4, 5, 6, 7, 8, -9.25;
  EXPECT_TRUE(same_bits(bvh.motion.frames, expected));
  // Two ROOTs (two skeletons in one file) are two joints with parent -1, and write back.
  const std::string two = "HIERARCHY ROOT a { OFFSET 0 0 0 CHANNELS 1 Xposition } "
                          "ROOT b { OFFSET 1 0 0 CHANNELS 1 Yrotation } "
                          "MOTION Frames: 1 Frame Time: 0.5\n3 4\n";
  const duet::Bvh pair = duet::parse_bvh(two);
  ASSERT_EQ(pair.hierarchy.joints.size(), 2u);
  EXPECT_EQ(pair.hierarchy.joints[1].parent, -1);
  EXPECT_EQ(pair.motion.channels, (std::vector<std::string>{"a.Xposition", "b.Yrotation"}));
  EXPECT_EQ(duet::parse_bvh(duet::to_bvh(pair.hierarchy, pair.motion)).hierarchy, pair.hierarchy);
}

TEST(BvhTest, WritesTextThatReadsBackBitForBit) {
  const duet::Bvh bvh = duet::parse_bvh(small);
  const std::string text = duet::to_bvh(bvh.hierarchy, bvh.motion);
  // The exact text: tabs, End Site after the joint's channels, shortest numbers, -0 kept.
  EXPECT_EQ(text,
            "HIERARCHY\nROOT Hips\n{\n\tOFFSET 0 0 0\n"
            "\tCHANNELS 6 Xposition Yposition Zposition Zrotation Yrotation Xrotation\n"
            "\tJOINT Spine\n\t{\n\t\tOFFSET 0.5 -1.25 2\n"
            "\t\tCHANNELS 3 Zrotation Xrotation Yrotation\n"
            "\t\tEnd Site\n\t\t{\n\t\t\tOFFSET 0 -0 1.02054\n\t\t}\n\t}\n"
            "\tJOINT Leg\n\t{\n\t\tOFFSET 1 2 3\n\t\tCHANNELS 0\n\t}\n}\n"
            "MOTION\nFrames: 2\nFrame Time: 0.0083333\n"
            "1 2 3 4 5 6 7 8 9\n-0 150 3 4 5 6 7 8 -9.25\n");
  const duet::Bvh again = duet::parse_bvh(text);
  EXPECT_EQ(again.hierarchy, bvh.hierarchy);
  EXPECT_TRUE(same_bits(again.motion.frames, bvh.motion.frames));
  EXPECT_EQ(again.motion.frame_period, bvh.motion.frame_period);
  // Values a decimal file cannot show in few digits survive too.
  duet::Recording motion = bvh.motion;
  motion.frames(0, 0) = 0.1 + 0.2;
  motion.frames(1, 0) = 1e-300;
  motion.frames(2, 0) = -1.7976931348623157e308;
  motion.frames(3, 0) = 5e-324;
  motion.frame_period = 1.0 / 3.0;
  const duet::Bvh exotic = duet::parse_bvh(duet::to_bvh(bvh.hierarchy, motion));
  EXPECT_TRUE(same_bits(exotic.motion.frames, motion.frames));
  EXPECT_EQ(exotic.motion.frame_period, 1.0 / 3.0);
  // Zero frames is a valid file (a hierarchy alone).
  motion.frames.resize(9, 0);
  const duet::Bvh none = duet::parse_bvh(duet::to_bvh(bvh.hierarchy, motion));
  EXPECT_EQ(none.motion.size(), 0);
  EXPECT_EQ(none.hierarchy, bvh.hierarchy);
}

TEST(BvhTest, WriterRefusesWhatItCannotWrite) {
  const duet::Bvh bvh = duet::parse_bvh(small);
  const auto refuses = [&](const duet::BvhHierarchy& h, const duet::Recording& m,
                           std::initializer_list<std::string> parts) {
    return support::throws_with([&] { (void)duet::to_bvh(h, m); }, parts);
  };
  duet::Recording motion = bvh.motion;
  motion.channels[7] = "Spine.Yrotation";
  EXPECT_TRUE(refuses(bvh.hierarchy, motion, {"to_bvh", "channel names that differ"}));
  motion = bvh.motion;
  motion.frames(4, 1) = std::nan("");
  EXPECT_TRUE(refuses(bvh.hierarchy, motion, {"NaN or Inf in frame 1"}));
  motion = bvh.motion;
  motion.frame_period = 0.0;
  EXPECT_TRUE(refuses(bvh.hierarchy, motion, {"frame period 0 s"}));
  duet::BvhHierarchy h = bvh.hierarchy;
  h.joints[2].name = "Spine";
  EXPECT_TRUE(refuses(h, bvh.motion, {"joint 2 repeats the name 'Spine' of joint 1"}));
  h = bvh.hierarchy;
  h.joints[2].name = "Left Leg";
  EXPECT_TRUE(refuses(h, bvh.motion, {"joint 2 name 'Left Leg' contains whitespace"}));
  h = bvh.hierarchy;
  h.joints[1].parent = 1;
  EXPECT_TRUE(refuses(h, bvh.motion, {"joint 1 ('Spine') has parent 1"}));
  // Leg (child of Hips) placed between Spine's children would come out in another order.
  h = bvh.hierarchy;
  h.joints.push_back({"Neck", 1, Eigen::Vector3d::Zero(), {}, std::nullopt});
  EXPECT_TRUE(refuses(h, bvh.motion, {"joint 3 ('Neck') follows a joint that is not its parent"}));
  h = bvh.hierarchy;
  h.joints[1].channels.push_back(BvhChannel::Zrotation);
  EXPECT_TRUE(refuses(h, bvh.motion, {"lists Zrotation twice"}));
  EXPECT_TRUE(refuses(duet::BvhHierarchy{}, duet::Recording{}, {"hierarchy has no joints"}));
}

// Parses `text` and checks the FormatError names the source, the line and the reason.
::testing::AssertionResult rejects(const std::string& text,
                                   std::initializer_list<std::string> parts) {
  const auto parse = [&] { (void)duet::parse_bvh(text, "bad.bvh"); };
  const ::testing::AssertionResult named =
      support::throws_with<FormatError>(parse, {"parse_bvh: 'bad.bvh': line "});
  if (!named) return named;
  return support::throws_with<FormatError>(parse, parts);
}

// `small` with the first occurrence of `from` replaced by `to`.
std::string edited(const std::string& from, const std::string& to) {
  std::string s = small;
  const std::size_t at = s.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  return s.replace(at, from.size(), to);
}

TEST(BvhTest, RejectsEveryMalformedClassNamingLineAndReason) {
  // Unknown keywords, in and outside joints.
  EXPECT_TRUE(rejects(edited("\tJOINT Leg", "\tBONE Leg"),
                      {"line 14, column 2: found 'BONE' inside joint 'Hips' (expected JOINT, "
                       "End Site or '}')"}));
  EXPECT_TRUE(rejects(edited("HIERARCHY", "HIERARCHIE"),
                      {"line 1, column 1: found 'HIERARCHIE' (expected the first keyword"}));
  EXPECT_TRUE(rejects("", {"line 1, column 1: found the end of the file"}));
  EXPECT_TRUE(rejects(edited("ROOT Hips", "ROOT"), {"line 3, column 1: ROOT is followed by '{'"}));
  EXPECT_TRUE(rejects(edited("MOTION", "MOTOIN"), {"line 20", "found 'MOTOIN' (expected ROOT or MOTION)"}));
  EXPECT_TRUE(rejects(edited("End Site", "End Sight"), {"line 9", "(expected 'Site' after 'End')"}));
  // Unbalanced braces: one too few (the root is never closed), one too many.
  EXPECT_TRUE(rejects(edited("\t}\r\n}\r\nMOTION", "\t}\r\nMOTION"),
                      {"line 19", "found 'MOTION' inside joint 'Hips'"}));
  EXPECT_TRUE(rejects(small.substr(0, small.find("}\r\nMOTION")),
                      {"line 19, column 1", "joint 'Hips' opened on line 2 is not closed (unbalanced"}));
  EXPECT_TRUE(rejects(edited("}\r\nMOTION", "}\r\n}\r\nMOTION"),
                      {"line 20, column 1: '}' closes no joint (unbalanced braces)"}));
  // CHANNELS counts that disagree with the channels listed, both ways, and out of range.
  EXPECT_TRUE(rejects(edited("CHANNELS 3 Zrotation", "CHANNELS 4 Zrotation"),
                      {"line 9", "CHANNELS 4 of joint 'Spine' (line 8) lists 3 channels, then "
                                 "'End'"}));
  EXPECT_TRUE(rejects(edited("CHANNELS 3 Zrotation", "CHANNELS 2 Zrotation"),
                      {"line 8", "CHANNELS 2 of joint 'Spine' (line 8) is followed by another "
                                 "channel 'Yrotation' (expected exactly 2 channels)"}));
  EXPECT_TRUE(rejects(edited("CHANNELS 0", "CHANNELS 7"), {"line 17", "from 0 to 6"}));
  EXPECT_TRUE(rejects(edited("Zrotation Xrotation Yrotation", "Zrotation Xrotation Zrotation"),
                      {"line 8", "'Zrotation' appears twice in joint 'Spine'"}));
  // Motion lines with more or fewer values than the hierarchy's 9 channels.
  EXPECT_TRUE(rejects(edited("1 2 3 4 5 6 7 8 9", "1 2 3 4 5 6 7 8 9 10"),
                      {"line 23, column 19: motion line 1 has more than 9 values (expected 9, "
                       "the hierarchy's channel count)"}));
  EXPECT_TRUE(rejects(edited("1 2 3 4 5 6 7 8 9", "1 2 3 4 5 6 7 8"),
                      {"line 23", "motion line 1 has 8 values (expected 9"}));
  // Frames: disagreeing with the motion lines.
  EXPECT_TRUE(rejects(edited("Frames: 2", "Frames: 1"),
                      {"line 24", "motion line 2 is more than Frames: 1 (line 21) says"}));
  EXPECT_TRUE(rejects(edited("Frames: 2", "Frames: 3"),
                      {"line 21", "Frames: 3 but the file has 2 motion lines"}));
  EXPECT_TRUE(rejects(edited("Frames: 2", "Frames: -2"), {"line 21", "whole number of frames"}));
  EXPECT_TRUE(rejects(edited("Frames: 2", "Frames 2"), {"line 21", "'Frames:' after MOTION"}));
  // A count bigger than the text could hold is refused before memory is reserved for it.
  // After the Frame Time line come 18 + 38 + 2 = 58 bytes (lines 23-25); a line of 9 values
  // takes at least 18, so (58 + 1) / 18 = 3 lines fit.
  EXPECT_TRUE(rejects(edited("Frames: 2", "Frames: 4000000000000000000"),
                      {"line 21", "Frames: 4000000000000000000 but only 58 bytes follow, room "
                                  "for at most 3 lines of 9 values"}));
  EXPECT_TRUE(rejects(edited("Frames: 2", "Frames: 99999999999999999999"),
                      {"line 21", "whole number of frames"}));
  // Non-finite or malformed numbers.
  EXPECT_TRUE(rejects(edited(" 7 8 9\n", " 7 nan 9\n"),
                      {"line 23, column 15: value 8 of motion line 1 is 'nan' (expected a "
                       "finite decimal number)"}));
  EXPECT_TRUE(rejects(edited("1.5e2", "1.5e999"), {"line 24", "'1.5e999'", "finite"}));
  EXPECT_TRUE(rejects(edited("1.5e2", "1.5,2"), {"line 24", "'1.5,2'"}));
  EXPECT_TRUE(rejects(edited("1.5e2", "+150"), {"line 24", "'+150'"}));
  EXPECT_TRUE(rejects(edited("OFFSET 1 2 3", "OFFSET 1 inf 3"),
                      {"line 16", "OFFSET of joint 'Leg' is 'inf' (expected a finite"}));
  EXPECT_TRUE(rejects(edited("OFFSET 1 2 3", "OFFSET 1 2"),
                      {"line 17", "OFFSET of joint 'Leg' is 'CHANNELS'"}));
  // Frame Time must be a period > 0.
  EXPECT_TRUE(rejects(edited(".0083333", "0"), {"line 22", "Frame Time: is '0' (expected a finite period > 0"}));
  EXPECT_TRUE(rejects(edited(".0083333", "-0.1"), {"line 22", "Frame Time: is '-0.1'"}));
  EXPECT_TRUE(rejects(edited(".0083333", ".0083333 fps"), {"line 22", "text after the Frame Time"}));
  // Repeated joint names, a second End Site, a blank line inside the motion.
  EXPECT_TRUE(rejects(edited("JOINT Leg", "JOINT Spine"),
                      {"line 14", "joint name 'Spine' was already used on line 6"}));
  EXPECT_TRUE(rejects(edited("\t}\r\n\tJOINT Leg", "\t\tEnd Site { OFFSET 0 0 0 }\r\n\t}\r\n\tJOINT Leg"),
                      {"line 13", "second End Site in joint 'Spine'"}));
  EXPECT_TRUE(rejects(edited("7 8 9\n", "7 8 9\n\n"), {"line 24", "motion line 2 is blank"}));
  // Truncated files: inside the hierarchy, inside a motion line, no MOTION at all.
  EXPECT_TRUE(rejects(small.substr(0, small.find("Yrotation\r\n")),
                      {"line 8", "lists 2 channels, then the end of the file"}));
  EXPECT_TRUE(rejects(small.substr(0, small.find(" 4 5 6 7 8 -9.25")),
                      {"line 24", "motion line 2 has 3 values (expected 9"}));
  EXPECT_TRUE(rejects(small.substr(0, small.find("Frames")), {"line 21", "'Frames:' after MOTION"}));
}

TEST(BvhTest, ReadsBothCmuFilesAsTheirTextSays) {
  const fs::path folder = support::reference_data("cmu");
  DUET_REQUIRE_REFERENCE_DATA(folder);
  for (const char* name : {"18_04.bvh", "19_04.bvh"}) {
    SCOPED_TRACE(name);
    const fs::path path = folder / name;
    const duet::Bvh bvh = duet::read_bvh(path);
    const auto& joints = bvh.hierarchy.joints;
    ASSERT_EQ(joints.size(), 31u);
    Index end_sites = 0;
    for (const duet::BvhJoint& joint : joints) end_sites += joint.end_site ? 1 : 0;
    EXPECT_EQ(end_sites, 7);
    EXPECT_EQ(bvh.hierarchy.channel_count(), 96);
    EXPECT_EQ(bvh.motion.dimension(), 96);
    EXPECT_EQ(bvh.motion.size(), 406);
    EXPECT_EQ(bvh.motion.frame_period, 0.0083333);
    EXPECT_EQ(bvh.motion.channels.front(), "Hips.Xposition");
    EXPECT_EQ(bvh.motion.channels[5], "Hips.Xrotation");
    EXPECT_EQ(bvh.motion.channels[54], "LeftShoulder.Zrotation");  // README: ch 54-56
    EXPECT_EQ(bvh.motion.channels.back(), "RThumb.Xrotation");
    // README's tree: the shoulders are children of Spine1, like Neck; the root offset is 0.
    const Index spine1 = bvh.hierarchy.find("Spine1");
    EXPECT_EQ(joints[static_cast<std::size_t>(bvh.hierarchy.find("Neck"))].parent, spine1);
    EXPECT_EQ(joints[static_cast<std::size_t>(bvh.hierarchy.find("LeftShoulder"))].parent, spine1);
    EXPECT_EQ(joints[static_cast<std::size_t>(bvh.hierarchy.find("RightShoulder"))].parent,
              spine1);
    EXPECT_EQ(joints[0].offset, Eigen::Vector3d::Zero());

    // Every value of the first (T-pose) and the last motion line, against the file's text:
    // from_chars of each token, bit for bit; and printing the read value with the file's 4
    // decimals gives the token back (the last line has 4 fixed decimals everywhere).
    const std::vector<std::string> lines = lines_of(slurp(path));
    ASSERT_EQ(lines.size(), 593u);  // wc -l: MOTION on 185, motion lines 188-593
    EXPECT_EQ(lines[184], "MOTION");
    const std::vector<std::string> first = tokens_of(lines[187]);
    const std::vector<std::string> last = tokens_of(lines[592]);
    ASSERT_EQ(first.size(), 96u);
    ASSERT_EQ(last.size(), 96u);
    for (Index c = 0; c < 96; ++c) {
      const auto i = static_cast<std::size_t>(c);
      EXPECT_EQ(bvh.motion.frames(c, 0), parse(first[i])) << first[i];
      EXPECT_EQ(bvh.motion.frames(c, 405), parse(last[i])) << last[i];
      char printed[32];
      std::snprintf(printed, sizeof printed, "%.4f", bvh.motion.frames(c, 405));
      EXPECT_EQ(std::string(printed), last[i]);
    }
  }
  // README: the T-pose starts 8.9859 17.7871 6.295 and has -21 at channel 9 (LeftUpLeg Z).
  const duet::Bvh a = duet::read_bvh(folder / "18_04.bvh");
  EXPECT_EQ(a.motion.frames(0, 0), 8.9859);
  EXPECT_EQ(a.motion.frames(2, 0), 6.295);
  EXPECT_EQ(a.motion.frames(9, 0), -21.0);
  EXPECT_EQ(a.motion.frames(3, 1), 170.158);  // line 189: "170.1580"
  // README: the largest absolute value of 18_04 is 329.574 (Hips Zrotation, not wrapped).
  EXPECT_NEAR(a.motion.frames.cwiseAbs().maxCoeff(), 329.574, 0.5e-3);
  // README: 19_04's left arm (ch 57-74) is exactly 0 in motion lines 2-66.
  const duet::Bvh b = duet::read_bvh(folder / "19_04.bvh");
  EXPECT_TRUE((b.motion.frames.block(57, 1, 18, 65).array() == 0.0).all());
  EXPECT_FALSE((b.motion.frames.block(57, 1, 18, 66).array() == 0.0).all());
}

TEST(BvhTest, CmuFilesRoundTripExactlyThroughFiles) {
  const fs::path folder = support::reference_data("cmu");
  DUET_REQUIRE_REFERENCE_DATA(folder);
  const fs::path out = fs::temp_directory_path() / "duet_bvh_round_trip.bvh";
  for (const char* name : {"18_04.bvh", "19_04.bvh"}) {
    SCOPED_TRACE(name);
    const duet::Bvh original = duet::read_bvh(folder / name);
    duet::write_bvh(original, out);
    const duet::Bvh again = duet::read_bvh(out);
    EXPECT_EQ(again.hierarchy, original.hierarchy);
    EXPECT_TRUE(same_bits(again.motion.frames, original.motion.frames));
    EXPECT_EQ(again.motion.frame_period, original.motion.frame_period);
    EXPECT_EQ(again.motion.channels, original.motion.channels);
    // Writing is a fixed point after one read.
    EXPECT_EQ(slurp(out), duet::to_bvh(again.hierarchy, again.motion));
  }
  fs::remove(out);
  // A malformed real file names the file and the line: drop the last value of motion line 3
  // (file line 190, README's layout).
  std::string text = slurp(folder / "18_04.bvh");
  std::size_t at = 0;
  for (int i = 0; i < 189; ++i) at = text.find('\n', at) + 1;
  const std::size_t cr = text.find('\r', at);
  text.erase(text.rfind(' ', cr), cr - text.rfind(' ', cr));
  EXPECT_TRUE(support::throws_with<FormatError>([&] { (void)duet::parse_bvh(text, "18_04.bvh"); },
                                                {"'18_04.bvh': line 190", "motion line 3 has 95 values (expected 96"}));
  EXPECT_TRUE(support::throws_with([&] { (void)duet::read_bvh(folder / "missing.bvh"); },
                                   {"read_bvh", "missing.bvh", "is not a readable file"}));
}

}  // namespace
}  // namespace bvh_test
