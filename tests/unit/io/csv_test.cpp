// The CSV reader and writer: exact round trips, the frame-period rule, and every malformed
// input class, each rejected naming the line and the column.

#include <duet/io/csv.hpp>

#include <support/support.hpp>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <initializer_list>
#include <iterator>
#include <limits>
#include <numbers>
#include <string>
#include <vector>

namespace csv_test {
namespace {

namespace fs = std::filesystem;
using duet::CsvOptions;
using duet::FormatError;
using duet::Index;

// Bit-for-bit equality, so -0 and 0 differ.
bool same_bits(const duet::Matrix& a, const duet::Matrix& b) {
  return a.rows() == b.rows() && a.cols() == b.cols() &&
         std::memcmp(a.data(), b.data(), sizeof(double) * static_cast<std::size_t>(a.size())) ==
             0;
}

bool same_bits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

// A recording (at least 3 frames, for the 10 special values) whose values are hard for decimal text: signed zero, extremes, subnormals,
// values with no short decimal form.
duet::Recording awkward(double period, Index frames) {
  duet::Recording r;
  r.frames = support::normal(4, frames, 7) * 123.456;
  const double special[] = {-0.0,
                            1e-300,
                            5e-324,
                            std::numeric_limits<double>::max(),
                            -std::numeric_limits<double>::max(),
                            0.1 + 0.2,
                            1.0 / 3.0,
                            std::numbers::pi,
                            -2.2250738585072014e-308,
                            1e22};
  for (std::size_t i = 0; i < std::size(special); ++i)
    r.frames.data()[static_cast<Index>(i)] = special[i];
  r.frame_period = period;
  r.channels = {"Hips.Xposition", "a b", "x:y", "ch4"};
  return r;
}

TEST(CsvTest, RoundTripsBitForBit) {
  // 0.1 with 3 steps: 0.1 * 3 reads back as 0.30000000000000004, whose mean step is not
  // 0.1; the t·Δ rule still gives 0.1 exactly. 1/120 is the CMU rate; 0.037 and 1/3 are
  // other periods with no short binary form.
  for (const double period : {0.1, 1.0 / 120.0, 0.037, 1.0 / 3.0, 0.05}) {
    for (const Index frames : {Index{3}, Index{4}, Index{57}}) {
      SCOPED_TRACE(::testing::Message() << "period " << period << ", frames " << frames);
      const duet::Recording r = awkward(period, frames);
      const duet::Recording back = duet::parse_csv(duet::to_csv(r));
      EXPECT_TRUE(same_bits(back.frames, r.frames));
      EXPECT_TRUE(same_bits(back.frame_period, r.frame_period)) << back.frame_period;
      EXPECT_EQ(back.channels, r.channels);
    }
  }
  // Through a file, with the exact text of a small recording.
  duet::Recording r;
  r.frames.resize(2, 3);
  r.frames << 1, -0.0, 1e-300, 0.5, 2.25, -1e300;
  r.frame_period = 0.25;
  r.channels = {"a", "b"};
  EXPECT_EQ(duet::to_csv(r), "time,a,b\n0,1,0.5\n0.25,-0,2.25\n0.5,1e-300,-1e+300\n");
  const fs::path path = fs::temp_directory_path() / "duet_csv_round_trip.csv";
  duet::write_csv(r, path);
  const duet::Recording back = duet::read_csv(path);
  fs::remove(path);
  EXPECT_TRUE(same_bits(back.frames, r.frames));
  EXPECT_EQ(back.frame_period, 0.25);
  EXPECT_EQ(back.channels, r.channels);
  EXPECT_EQ(back.layout, duet::ChannelLayout::Scalars);
}

TEST(CsvTest, ReadsTheFormatsVariants) {
  // CRLF and LF mixed, no final line ending, a byte order mark, no time column.
  const CsvOptions at_50hz{.frame_period = 0.02};
  const duet::Recording r =
      duet::parse_csv("\xEF\xBB\xBFx,y\r\n1,2\n3.5,-4e2\r\n.5,6.", "m.csv", at_50hz);
  duet::Matrix expected(2, 3);
  expected << 1, 3.5, 0.5, 2, -400, 6;
  EXPECT_TRUE(same_bits(r.frames, expected));
  EXPECT_EQ(r.channels, (std::vector<std::string>{"x", "y"}));
  EXPECT_EQ(r.frame_period, 0.02);
  // Times printed with 4 decimals at 120 Hz: the period is the mean step, (1 − 0) / 120.
  std::string text = "time,v\n";
  for (int t = 0; t <= 120; ++t) {
    char line[64];
    std::snprintf(line, sizeof line, "%.4f,%d\n", t / 120.0, t);
    text += line;
  }
  const duet::Recording jittered = duet::parse_csv(text);
  EXPECT_EQ(jittered.frame_period, 1.0 / 120.0);
  EXPECT_EQ(jittered.size(), 121);
  EXPECT_EQ(jittered.frames(0, 120), 120.0);
  // An explicit period wins, and the times are checked against it: 0.0083 is 0.4 % off,
  // after 120 frames 0.48 of a period, beyond the default quarter.
  EXPECT_EQ(duet::parse_csv(text, "t.csv", {.frame_period = 1.0 / 120.0}).frame_period,
            1.0 / 120.0);
  EXPECT_TRUE(support::throws_with<FormatError>(
      [&] { (void)duet::parse_csv(text, "t.csv", {.frame_period = 0.0083}); },
      {"parse_csv: 't.csv': line ", "from the even grid of period 0.0083 s"}));
  // Times need not start at 0.
  EXPECT_EQ(duet::parse_csv("time,v\n10,1\n10.5,2\n11,3\n").frame_period, 0.5);
  // The layout comes from the options.
  EXPECT_EQ(duet::parse_csv("time,x,y,z\n0,1,2,3\n1,1,2,3\n", "<memory>",
                            {.layout = duet::ChannelLayout::XyzTriples})
                .layout,
            duet::ChannelLayout::XyzTriples);
}

::testing::AssertionResult rejects(const std::string& text,
                                   std::initializer_list<std::string> parts,
                                   const CsvOptions& options = {}) {
  const auto parse = [&] { (void)duet::parse_csv(text, "bad.csv", options); };
  const ::testing::AssertionResult named =
      support::throws_with<FormatError>(parse, {"parse_csv: 'bad.csv'"});
  if (!named) return named;
  return support::throws_with<FormatError>(parse, parts);
}

TEST(CsvTest, RejectsEveryMalformedClassNamingLineAndColumn) {
  const std::string head = "time,a,b\n0,1,2\n";
  // Wrong field count, both ways.
  EXPECT_TRUE(rejects(head + "1,3,4,5\n", {"line 3, column 7 starts field 4 (expected 3 fields"}));
  EXPECT_TRUE(rejects(head + "1,3\n", {"line 3, column 4 ends the line after 2 fields (expected 3"}));
  EXPECT_TRUE(rejects(head + "1,3,\n", {"line 3, column 5 (field 3, 'b') is ''"}));
  // Bad numbers: garbage, a partial number, spaces, a plus sign, a quoted value.
  EXPECT_TRUE(rejects(head + "1,abc,4\n",
                      {"line 3, column 3 (field 2, 'a') is 'abc' (expected a finite decimal "
                       "number filling the field)"}));
  EXPECT_TRUE(rejects(head + "1,3,4.5x\n", {"line 3, column 5 (field 3, 'b') is '4.5x'"}));
  EXPECT_TRUE(rejects(head + "1, 3,4\n", {"line 3, column 3", "' 3'"}));
  EXPECT_TRUE(rejects(head + "1,+3,4\n", {"line 3, column 3", "'+3'"}));
  EXPECT_TRUE(rejects(head + "1,\"3\",4\n", {"line 3, column 3", "'\"3\"'"}));
  EXPECT_TRUE(rejects(head + "1,3,4\r\r\n", {"line 3, column 5", "'4\r'"}));
  // NaN, infinities, out of range.
  EXPECT_TRUE(rejects(head + "1,nan,4\n", {"line 3, column 3", "'nan'", "finite"}));
  EXPECT_TRUE(rejects(head + "1,3,-inf\n", {"line 3, column 5", "'-inf'"}));
  EXPECT_TRUE(rejects(head + "1,3,1e999\n", {"line 3, column 5", "'1e999'"}));
  EXPECT_TRUE(rejects("time,a\n0,1\ninf,2\n", {"line 3, column 1 (field 1, 'time') is 'inf'"}));
  // Header problems: empty text, no channels, empty, repeated, quoted or padded names.
  EXPECT_TRUE(rejects("", {"'bad.csv' is empty (expected a header row"}));
  EXPECT_TRUE(rejects("\n0\n", {"line 1, column 1 (field 1) is the channel name '', which is "
                                "empty"}));
  EXPECT_TRUE(rejects("time\n0\n1\n", {"line 1 names no channels"}));
  EXPECT_TRUE(rejects("time,a,,b\n", {"line 1, column 8 (field 3)", "'', which is empty"}));
  EXPECT_TRUE(rejects("time,a,b,a\n", {"line 1, column 10 (field 4) repeats the channel name 'a'"}));
  EXPECT_TRUE(rejects("a,\"b\"\n", {"line 1, column 3 (field 2)", "contains a comma, a double quote"}));
  EXPECT_TRUE(rejects("a, b\n", {"line 1, column 3 (field 2)", "starts or ends with a space"}));
  // Blank lines, a header without frames.
  EXPECT_TRUE(rejects(head + "\n1,3,4\n", {"line 3 is blank (expected 3 comma-separated fields)"}));
  EXPECT_TRUE(rejects(head + "\r\n", {"line 3 is blank"}));
  EXPECT_TRUE(rejects("time,a,b\n", {"has a header but no frames"}));
  // Times: not increasing, not evenly spaced (a dropped frame), no period to be had.
  EXPECT_TRUE(rejects(head + "0,3,4\n",
                      {"line 3, column 1 (field 1, 'time') is 0 (expected a time after the "
                       "previous line's 0)"}));
  EXPECT_TRUE(rejects(head + "1,3,4\n0.5,5,6\n", {"line 4, column 1", "expected a time after"}));
  // Times 0 1 2 4 5 (frame 3 dropped): mean step 1.25; frame 1 lies 0.25 s = 0.2 periods
  // off the grid, within the default 0.25; frame 2 0.5 s = 0.4 periods, beyond it.
  EXPECT_TRUE(rejects("time,a\n0,1\n1,1\n2,1\n4,1\n5,1\n",
                      {"line 4, column 1 (field 1, 'time') is 2, -0.5 s from the even grid of "
                       "period 1.25 s (expected at most CsvOptions::time_tolerance = 0.25"}));
  EXPECT_TRUE(rejects("a,b\n1,2\n", {"has no 'time' column (expected a first column 'time'"}));
  EXPECT_TRUE(rejects("time,a\n0,1\n", {"has one frame, so its time column gives no frame period"}));
  EXPECT_EQ(duet::parse_csv("time,a\n0,1\n", "one", {.frame_period = 0.5}).frame_period, 0.5);
  // Options out of range are bad arguments.
  EXPECT_TRUE(support::throws_with([] { (void)duet::parse_csv("a\n1\n", "x", {.frame_period = -1.0}); },
                                   {"CsvOptions::frame_period is -1"}));
  EXPECT_TRUE(support::throws_with(
      [] { (void)duet::parse_csv("a\n1\n", "x", {.frame_period = 1.0, .time_tolerance = 0.6}); },
      {"CsvOptions::time_tolerance is 0.6 (expected a fraction of the frame period in [0, 0.5])"}));
  // A missing file names itself, through read_csv.
  EXPECT_TRUE(support::throws_with([] { (void)duet::read_csv("/nonexistent/duet.csv"); },
                                   {"read_csv: '/nonexistent/duet.csv' is not a readable file"}));
}

TEST(CsvTest, WriterRefusesWhatTheReaderWouldNotReadBack) {
  duet::Recording r;
  r.frames = duet::Matrix::Ones(2, 3);
  r.channels = {"a", "b"};
  const auto refuses = [](const duet::Recording& bad, std::initializer_list<std::string> parts) {
    return support::throws_with([&] { (void)duet::to_csv(bad); }, parts);
  };
  duet::Recording bad = r;
  bad.channels = {"a", "b,c"};
  EXPECT_TRUE(refuses(bad, {"to_csv: channel 1 name 'b,c' contains a comma"}));
  bad.channels = {"a", "a"};
  EXPECT_TRUE(refuses(bad, {"channel 1 repeats the name 'a'"}));
  bad.channels = {" a", "b"};
  EXPECT_TRUE(refuses(bad, {"channel 0 name ' a' starts or ends with a space"}));
  bad.channels = {};
  EXPECT_TRUE(refuses(bad, {"recording has no channel names"}));
  bad = r;
  bad.frames(1, 2) = std::numeric_limits<double>::infinity();
  EXPECT_TRUE(refuses(bad, {"NaN or Inf in frame 2"}));
  bad = r;
  bad.frame_period = 0.0;
  EXPECT_TRUE(refuses(bad, {"frame period 0 s"}));
  bad = r;
  bad.frames.resize(2, 0);
  EXPECT_TRUE(refuses(bad, {"is empty"}));
  EXPECT_TRUE(support::throws_with([&] { duet::write_csv(r, "/nonexistent/dir/x.csv"); },
                                   {"write_csv: cannot open '/nonexistent/dir/x.csv'"}));
}

}  // namespace
}  // namespace csv_test
