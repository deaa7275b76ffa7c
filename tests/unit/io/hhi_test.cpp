// The HHI reader on small files written here and on the real data4 folder (read from
// DUET_DATA; see tests/support/reference_data.hpp), whose facts come from
// ../shared/data/hhi/README.md.

#include <duet/io/hhi.hpp>

#include <support/reference_data.hpp>
#include <support/support.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <initializer_list>
#include <map>
#include <string>
#include <vector>

namespace hhi_test {
namespace {

namespace fs = std::filesystem;
using duet::FormatError;
using duet::HhiReadOptions;
using duet::HhiTruncated;
using duet::Index;

// A fresh folder per test, removed afterwards.
class HhiFiles : public ::testing::Test {
 protected:
  void SetUp() override {
    const ::testing::TestInfo* info = ::testing::UnitTest::GetInstance()->current_test_info();
    folder_ = fs::temp_directory_path() /
              (std::string("duet_hhi_") + info->test_suite_name() + "_" + info->name());
    fs::remove_all(folder_);
    fs::create_directories(folder_);
  }
  void TearDown() override { fs::remove_all(folder_); }

  // Writes `text` to `name` in the folder (creating subfolders) and returns the path.
  fs::path write(const std::string& name, const std::string& text) const {
    const fs::path path = folder_ / name;
    fs::create_directories(path.parent_path());
    std::ofstream(path, std::ios::binary) << text;
    return path;
  }

  fs::path folder_;
};

// Value of channel c in frame t of the synthetic files: exact in binary and in decimal.
double value(Index t, Index c) { return static_cast<double>(100 * t + c) + 0.25; }

// One valid line: time step `dt` as written, then 8, then 24 values.
std::string line(Index t, const std::string& dt = "0.0325") {
  std::string s = dt + " 8";
  for (Index c = 0; c < 24; ++c) s += " " + std::to_string(value(t, c));
  return s + "\n";
}

std::string lines(Index count) {
  std::string s;
  for (Index t = 0; t < count; ++t) s += line(t, "0.03" + std::to_string(t + 1));
  return s;
}

// Replaces field `f` (1-based) of a line.
std::string with_field(std::string s, int f, const std::string& text) {
  std::size_t start = 0;
  for (int i = 1; i < f; ++i) start = s.find(' ', start) + 1;
  const std::size_t stop = std::min(s.find(' ', start), s.find('\n', start));
  return s.replace(start, stop - start, text);
}

TEST_F(HhiFiles, ReadsAFileTransposedWithNamesAndTimeSteps) {
  const fs::path path = write("a.txt", lines(3));
  const duet::HhiFile file = duet::read_hhi_file(path);
  ASSERT_EQ(file.frames.rows(), 24);
  ASSERT_EQ(file.frames.cols(), 3);
  for (Index t = 0; t < 3; ++t)
    for (Index c = 0; c < 24; ++c) EXPECT_EQ(file.frames(c, t), value(t, c));
  EXPECT_EQ(file.layout, duet::ChannelLayout::XyzTriples);
  ASSERT_EQ(file.channels.size(), 24u);
  EXPECT_EQ(file.channels[0], "torso.x");
  EXPECT_EQ(file.channels[5], "head.z");
  EXPECT_EQ(file.channels[6], "right_shoulder.x");
  EXPECT_EQ(file.channels[9], "left_shoulder.x");
  EXPECT_EQ(file.channels[23], "left_hand.z");
  EXPECT_EQ(file.channels, duet::hhi_channels());
  ASSERT_EQ(file.time_steps.size(), 3);
  EXPECT_EQ(file.time_steps[0], 0.031);  // from_chars rounds correctly, as the literal does
  EXPECT_EQ(file.time_steps[2], 0.033);
  // The frame period is the mean time step; rounding of the sum only (3 additions).
  EXPECT_NEAR(file.frame_period, 0.032, 1e-17);
  EXPECT_EQ(file.dropped_lines, 0);
  // It is a Recording: slicing keeps the recording.
  const duet::Recording r = duet::read_hhi_file(path);
  EXPECT_EQ(r.frames, file.frames);
}

TEST_F(HhiFiles, RejectsMalformedLinesNamingFileLineAndField) {
  const auto rejects = [&](const std::string& text, std::initializer_list<std::string> parts) {
    const fs::path path = write("bad.txt", text);
    const auto read = [&] { (void)duet::read_hhi_file(path); };
    return support::throws_with<FormatError>(read, parts) &&
           support::throws_with<FormatError>(read, {"read_hhi_file: '", "bad.txt': line "});
  };
  // Wrong field count in the middle of the file.
  const std::string line2 = line(1);
  std::string short_mid = lines(1) + line2.substr(0, line2.rfind(' ')) + "\n" + line(2);
  EXPECT_TRUE(rejects(short_mid, {"read_hhi_file", "line 2 has 25 fields (expected 26"}));
  EXPECT_TRUE(
      rejects(lines(1) + with_field(line(1), 26, "1 2") + line(2), {"line 2 has 27 fields"}));
  // A double space is an empty field, not a separator.
  EXPECT_TRUE(
      rejects(lines(1) + with_field(line(1), 4, " 5.5") + line(2), {"line 2 has 27 fields"}));
  // NaN, infinity, garbage, a number that does not fill its field. Field 7 of "0.0325 8 "
  // + the values starts at the column after six values.
  EXPECT_TRUE(rejects(lines(2) + with_field(line(2), 7, "nan") + line(3),
                      {"line 3, field 7 (column ", "is 'nan' (expected a finite decimal number)"}));
  EXPECT_TRUE(
      rejects(with_field(line(0), 3, "-inf"), {"line 1, field 3 (column 10) is '-inf'", "finite"}));
  EXPECT_TRUE(rejects(with_field(line(0), 26, "12.5x"), {"line 1, field 26", "'12.5x'"}));
  EXPECT_TRUE(rejects(with_field(line(0), 26, "1e999"), {"line 1, field 26", "'1e999'"}));
  // Field 2 is the joint count 8.
  EXPECT_TRUE(rejects(lines(1) + with_field(line(1), 2, "7"),
                      {"line 2, field 2 (column 8) is '7' (expected the joint count 8)"}));
  EXPECT_TRUE(rejects(with_field(line(0), 2, "8.0"), {"field 2", "'8.0'"}));
  // Time steps are positive.
  EXPECT_TRUE(rejects(with_field(line(0), 1, "0"),
                      {"line 1, field 1 (column 1) is '0' (expected a time step > 0 seconds)"}));
  EXPECT_TRUE(rejects(with_field(line(0), 1, "-0.03"), {"field 1", "time step > 0"}));
  // An empty file has no frames.
  EXPECT_TRUE(
      support::throws_with<FormatError>([&] { (void)duet::read_hhi_file(write("empty.txt", "")); },
                                        {"empty.txt' has no complete frames (0 lines"}));
  // A blank line in the middle has no fields.
  EXPECT_TRUE(rejects(lines(1) + "\n" + line(1), {"line 2 has 0 fields"}));
  // A missing file is a bad argument, not a malformed one.
  EXPECT_TRUE(support::throws_with([&] { (void)duet::read_hhi_file(folder_ / "missing.txt"); },
                                   {"read_hhi_file", "missing.txt", "is not a readable file"}));
  EXPECT_TRUE(support::throws_with([&] { (void)duet::read_hhi_file(folder_); },
                                   {"is not a readable file"}));
}

TEST_F(HhiFiles, DetectsATruncatedLastLineAndDropsItOnRequest) {
  const std::string third = line(2);
  // Cut inside field 23: 22 complete-or-partial fields remain, and no final newline.
  std::size_t cut = 0;
  for (int i = 0; i < 22; ++i) cut = third.find(' ', cut) + 1;
  const std::string cut_text = lines(2) + third.substr(0, cut + 3);
  const fs::path cut_file = write("cut.txt", cut_text);
  EXPECT_TRUE(support::throws_with<FormatError>(
      [&] { (void)duet::read_hhi_file(cut_file); },
      {"cut.txt", "line 3 is truncated (23 of 26 fields, no final newline", "HhiTruncated::Drop"}));
  const duet::HhiFile dropped = duet::read_hhi_file(cut_file, {.truncated = HhiTruncated::Drop});
  EXPECT_EQ(dropped.frames.cols(), 2);
  EXPECT_EQ(dropped.time_steps.size(), 2);
  EXPECT_EQ(dropped.dropped_lines, 1);
  EXPECT_EQ(dropped.frames(23, 1), value(1, 23));

  // All 26 fields but no final newline: still truncated (the last number may be cut).
  const std::string unterminated = lines(3).substr(0, lines(3).size() - 1);
  const fs::path no_newline = write("no_newline.txt", unterminated);
  EXPECT_TRUE(support::throws_with<FormatError>(
      [&] { (void)duet::read_hhi_file(no_newline); },
      {"line 3 is truncated (26 of 26 fields, no final newline"}));
  EXPECT_EQ(duet::read_hhi_file(no_newline, {.truncated = HhiTruncated::Drop}).dropped_lines, 1);

  // A short last line that does end in a newline is truncated too.
  const std::string short_last = lines(2) + third.substr(0, cut - 1) + "\n";
  const fs::path short_file = write("short.txt", short_last);
  EXPECT_TRUE(support::throws_with<FormatError>([&] { (void)duet::read_hhi_file(short_file); },
                                                {"line 3 is truncated (22 of 26 fields;"}));
  EXPECT_EQ(duet::read_hhi_file(short_file, {.truncated = HhiTruncated::Drop}).frames.cols(), 2);

  // Dropping only applies to the last line, and leaves at least one frame.
  const fs::path only = write("only.txt", third.substr(0, cut));
  EXPECT_TRUE(support::throws_with<FormatError>(
      [&] { (void)duet::read_hhi_file(only, {.truncated = HhiTruncated::Drop}); },
      {"only.txt", "has no complete frames (1 lines"}));
}

TEST_F(HhiFiles, PairsMustAgreeOnFrameCountAndTimeSteps) {
  const fs::path a = write("a.txt", lines(3));
  const fs::path b = write("b.txt", lines(3));
  const duet::HhiDemonstration d = duet::read_hhi(a, b);
  EXPECT_EQ(d.user.frames, d.responder.frames);
  EXPECT_EQ(d.time_steps.size(), 3);
  EXPECT_EQ(d.user.frame_period, d.responder.frame_period);
  EXPECT_EQ(d.user_dropped_lines + d.responder_dropped_lines, 0);

  // A time step that differs in its text, even by one digit, names both files and the line.
  const fs::path c = write("c.txt", lines(1) + line(1, "0.0320") + line(2, "0.033"));
  EXPECT_TRUE(support::throws_with<FormatError>(
      [&] { (void)duet::read_hhi(a, c); },
      {"read_hhi", "a.txt", "c.txt", "differ on line 2 in field 1", "'0.032' vs '0.0320'"}));
  // Different counts without truncation are an error, with or without Drop.
  const fs::path shorter = write("shorter.txt", lines(2));
  for (const HhiTruncated mode : {HhiTruncated::Error, HhiTruncated::Drop})
    EXPECT_TRUE(support::throws_with<FormatError>(
        [&] { (void)duet::read_hhi(a, shorter, {.truncated = mode}); },
        {"a.txt' has 3 frames and '", "shorter.txt' has 2", "synchronised"}));
}

TEST_F(HhiFiles, DropTrimsATruncatedPairToTheShorterCompleteLength) {
  // Like the README's pair: 3 and 4 complete frames, each followed by a cut line.
  const std::string partial = line(9).substr(0, 40);
  const fs::path a = write("a.txt", lines(3) + partial);
  const fs::path b = write("b.txt", lines(4) + partial);
  EXPECT_TRUE(support::throws_with<FormatError>([&] { (void)duet::read_hhi(a, b); },
                                                {"a.txt", "line 4 is truncated"}));
  const duet::HhiDemonstration d = duet::read_hhi(a, b, {.truncated = HhiTruncated::Drop});
  EXPECT_EQ(d.user.size(), 3);
  EXPECT_EQ(d.responder.size(), 3);
  EXPECT_EQ(d.user_dropped_lines, 1);       // the cut line 4
  EXPECT_EQ(d.responder_dropped_lines, 2);  // complete line 4 and the cut line 5
  EXPECT_EQ(d.responder.frames(0, 2), value(2, 0));
  // The mean of 0.031, 0.032, 0.033: only the kept lines count.
  EXPECT_NEAR(d.user.frame_period, 0.032, 1e-17);
}

TEST_F(HhiFiles, CataloguesFoldersSortedWithAnnotations) {
  for (const std::string name :
       {"waving/pair_1_rec_0", "waving/pair_0_rec_1", "waving/pair_0_rec_0", "rocket/pair_2_rec_1",
        "rocket/pair_10_rec_0"}) {
    write(name + "_user_1.txt", lines(2));
    write(name + "_user_2.txt", lines(2));
  }
  write("waving/README.md", "not a recording");
  write("annotation.txt", "w 1 0 29 270 0\nr 2 1 5 9 1\ns 7 0 1 2 0\n");
  const std::vector<duet::HhiRecording> all = duet::hhi_catalogue(folder_);
  ASSERT_EQ(all.size(), 5u);
  const std::vector<std::string> order = {"rocket/pair_2_rec_1", "rocket/pair_10_rec_0",
                                          "waving/pair_0_rec_0", "waving/pair_0_rec_1",
                                          "waving/pair_1_rec_0"};
  for (std::size_t i = 0; i < all.size(); ++i) EXPECT_EQ(all[i].name(), order[i]);
  EXPECT_EQ(all[0].user_1.filename(), "pair_2_rec_1_user_1.txt");
  EXPECT_EQ(all[0].user_2.filename(), "pair_2_rec_1_user_2.txt");
  ASSERT_TRUE(all[0].annotation.has_value());
  EXPECT_EQ(*all[0].annotation, (std::pair<Index, Index>{5, 9}));
  EXPECT_EQ(all[0].leader, 1);
  EXPECT_FALSE(all[1].annotation.has_value());
  EXPECT_FALSE(all[1].leader.has_value());
  ASSERT_TRUE(all[4].annotation.has_value());
  EXPECT_EQ(*all[4].annotation, (std::pair<Index, Index>{29, 270}));
  EXPECT_EQ(all[4].leader, 0);
  // Direction picks who is the user.
  write("waving/pair_1_rec_0_user_2.txt", lines(1) + line(7, "0.032"));
  const duet::HhiDemonstration forward = duet::read_hhi(all[4], duet::HhiDirection::User1ToUser2);
  const duet::HhiDemonstration backward = duet::read_hhi(all[4], duet::HhiDirection::User2ToUser1);
  EXPECT_EQ(forward.responder.frames(0, 1), value(7, 0));
  EXPECT_EQ(backward.user.frames(0, 1), value(7, 0));
}

TEST_F(HhiFiles, CatalogueRejectsBadFoldersAndAnnotations) {
  EXPECT_TRUE(support::throws_with([&] { (void)duet::hhi_catalogue(folder_ / "nope"); },
                                   {"hhi_catalogue", "nope", "is not a folder"}));
  EXPECT_TRUE(
      support::throws_with([&] { (void)duet::hhi_catalogue(folder_); }, {"holds no recordings"}));
  write("waving/pair_0_rec_0_user_1.txt", lines(2));
  EXPECT_TRUE(support::throws_with<FormatError>(
      [&] { (void)duet::hhi_catalogue(folder_); },
      {"pair_0_rec_0_user_1.txt' has no partner", "waving/pair_0_rec_0"}));
  write("waving/pair_0_rec_0_user_2.txt", lines(2));
  const auto bad_annotation = [&](const std::string& text,
                                  std::initializer_list<std::string> parts) {
    write("annotation.txt", text);
    return support::throws_with<FormatError>([&] { (void)duet::hhi_catalogue(folder_); }, parts);
  };
  EXPECT_TRUE(bad_annotation("w 0 0 1 2 0\nx 0 0 1 2 0\n",
                             {"annotation.txt", "line 2, field 1 is 'x' (expected w, s, r or p)"}));
  EXPECT_TRUE(bad_annotation("w 0 0 5 2 0\n", {"line 1, fields 4-5 are '5' '2'"}));
  EXPECT_TRUE(bad_annotation("w 0 0 1 2 2\n", {"line 1, field 6 is '2'"}));
  EXPECT_TRUE(bad_annotation("w 0 0 1 2\n", {"line 1 has 5 fields (expected 6"}));
  EXPECT_TRUE(bad_annotation("w 0 -1 1 2 0\n", {"line 1, field 3 is '-1'"}));
  EXPECT_TRUE(
      bad_annotation("w 0 0 1 2 0\nw 0 0 3 4 1\n", {"line 2 annotates waving/pair_0_rec_0 again"}));
}

// ---- The real data ---------------------------------------------------------------------

TEST(HhiData, CatalogueHoldsTheReadmesRecordingsAndAnnotations) {
  const fs::path folder = support::reference_data("hhi/data4");
  DUET_REQUIRE_REFERENCE_DATA(folder);
  const std::vector<duet::HhiRecording> all = duet::hhi_catalogue(folder);
  ASSERT_EQ(all.size(), 36u);  // README: 10 waving, 10 shaking, 8 rocket, 8 parachute
  std::map<std::string, int> count;
  int annotated = 0;
  for (const duet::HhiRecording& r : all) {
    ++count[r.interaction];
    // README: annotation.txt covers pairs 1–4, one line per recording; pair 0 has none.
    EXPECT_EQ(r.annotation.has_value(), r.pair >= 1) << r.name();
    annotated += r.annotation.has_value();
  }
  EXPECT_EQ(count, (std::map<std::string, int>{
                       {"parachute", 8}, {"rocket", 8}, {"shaking", 10}, {"waving", 10}}));
  EXPECT_EQ(annotated, 32);
  EXPECT_EQ(all.front().name(), "parachute/pair_1_rec_0");
  EXPECT_EQ(all.back().name(), "waving/pair_4_rec_1");
  // annotation.txt's first line is "w 1 0 29 270 0".
  const auto w10 = std::find_if(all.begin(), all.end(), [](const duet::HhiRecording& r) {
    return r.name() == "waving/pair_1_rec_0";
  });
  ASSERT_NE(w10, all.end());
  EXPECT_EQ(*w10->annotation, (std::pair<Index, Index>{29, 270}));
  EXPECT_EQ(w10->leader, 0);
}

TEST(HhiData, EveryRecordingReadsAndTheFrameTotalsMatchTheReadme) {
  const fs::path folder = support::reference_data("hhi/data4");
  DUET_REQUIRE_REFERENCE_DATA(folder);
  std::map<std::string, Index> total;
  Index frames = 0;
  double steps = 0.0, shortest = 1.0, longest = 0.0;
  double unequal = 0.0;  // largest |d(torso, shoulder 2) − d(torso, shoulder 3)|, mm
  for (const duet::HhiRecording& r : duet::hhi_catalogue(folder)) {
    const bool truncated = r.name() == "shaking/pair_0_rec_1";
    // Strict reading succeeds on every file but the truncated pair.
    const duet::HhiReadOptions options{.truncated =
                                           truncated ? HhiTruncated::Drop : HhiTruncated::Error};
    const duet::HhiDemonstration d = duet::read_hhi(r, duet::HhiDirection::User1ToUser2, options);
    total[r.interaction] += d.user.size();
    frames += d.user.size();
    EXPECT_EQ(d.user_dropped_lines + d.responder_dropped_lines, truncated ? 3 : 0) << r.name();
    EXPECT_EQ(d.user.frame_period, d.time_steps.mean()) << r.name();
    steps += d.time_steps.sum();
    shortest = std::min(shortest, d.time_steps.minCoeff());
    longest = std::max(longest, d.time_steps.maxCoeff());
    // README: every annotation's stop is <= T.
    if (r.annotation) {
      EXPECT_LE(r.annotation->second, d.user.size()) << r.name();
    }
    for (const duet::Recording* person : {&d.user, &d.responder})
      for (Index t = 0; t < person->size(); ++t) {
        const Eigen::Vector3d torso = person->frames.col(t).segment<3>(0);
        const double to_right = (person->frames.col(t).segment<3>(6) - torso).norm();
        const double to_left = (person->frames.col(t).segment<3>(9) - torso).norm();
        unequal = std::max(unequal, std::abs(to_right - to_left));
      }
  }
  // README's table: 3079 + 2897 + 1669 + 2067 = 9712, with 44 frames for the truncated
  // recording (its 45th complete user_2 line has no user_1 partner).
  EXPECT_EQ(total["waving"], 3079);
  EXPECT_EQ(total["shaking"], 2897);
  EXPECT_EQ(total["rocket"], 1669);
  EXPECT_EQ(total["parachute"], 2067);
  EXPECT_EQ(frames, 9712);
  // README: mean Δt 33.37 ms (rounded to the digits shown), max 53.8 ms. Its "min 18.2 ms" is
  // not in the files: the smallest field 1 of any line, complete or cut, is 0.0191111564636
  // (shaking/pair_0_rec_0_user_1.txt line 344; checked with a Python scan of every line).
  EXPECT_NEAR(steps / static_cast<double>(frames), 0.03337, 0.000005);
  EXPECT_EQ(shortest, 0.0191111564636);
  EXPECT_NEAR(longest, 0.0538, 0.00005);
  // README: the torso is exactly equidistant from joints 2 and 3. The coordinates are float32
  // values printed in decimal (float32 spacing 1.2e-4 mm between 1 and 2 m), so "exactly"
  // holds to the float32 rounding of the tracker's own arithmetic: measured 1.58e-3 mm
  // (parachute/pair_1_rec_1_user_2.txt line 197, about 13 float32 steps); the bound,
  // 4e-3 mm (about 32 steps), is still 10^4 times below the bone-length noise (10-100 mm).
  EXPECT_LT(unequal, 4e-3);
  std::printf(
      "[ measured ] HHI: %lld frame pairs, mean time step %.5f s, torso-shoulder "
      "distance mismatch at most %.2e mm\n",
      static_cast<long long>(frames), steps / static_cast<double>(frames), unequal);
}

TEST(HhiData, FirstValuesAreTheFilesDecimalsExactly) {
  const fs::path file = support::reference_data("hhi/data4/waving/pair_0_rec_0_user_1.txt");
  DUET_REQUIRE_REFERENCE_DATA(file);
  const duet::HhiFile f = duet::read_hhi_file(file);
  // Line 1 begins "0.0348978042603 8 -317.523193359 -225.502990723 1480.41577148 …" and ends
  // "… -394.946838379 1215.91540527"; std::from_chars rounds as the compiler does.
  EXPECT_EQ(f.time_steps[0], 0.0348978042603);
  EXPECT_EQ(f.frames(0, 0), -317.523193359);
  EXPECT_EQ(f.frames(1, 0), -225.502990723);
  EXPECT_EQ(f.frames(2, 0), 1480.41577148);
  EXPECT_EQ(f.frames(23, 0), 1215.91540527);
  EXPECT_EQ(f.frames(0, 1), -317.190368652);  // line 2, first joint coordinate
  EXPECT_EQ(f.size(), 301);
}

TEST(HhiData, TheTruncatedPairIsReportedOrTrimmedTo44Frames) {
  const fs::path folder = support::reference_data("hhi/data4/shaking");
  DUET_REQUIRE_REFERENCE_DATA(folder);
  const fs::path user_1 = folder / "pair_0_rec_1_user_1.txt";
  const fs::path user_2 = folder / "pair_0_rec_1_user_2.txt";
  // README: 16,384 bytes each, last line cut after 22 and 20 fields; 44 and 45 complete frames.
  EXPECT_TRUE(support::throws_with<FormatError>(
      [&] { (void)duet::read_hhi_file(user_1); },
      {"pair_0_rec_1_user_1.txt", "line 45 is truncated (22 of 26 fields, no final newline"}));
  EXPECT_TRUE(support::throws_with<FormatError>(
      [&] { (void)duet::read_hhi_file(user_2); },
      {"pair_0_rec_1_user_2.txt", "line 46 is truncated (20 of 26 fields"}));
  EXPECT_TRUE(support::throws_with<FormatError>([&] { (void)duet::read_hhi(user_1, user_2); },
                                                {"line 45 is truncated"}));
  const HhiReadOptions drop{.truncated = HhiTruncated::Drop};
  EXPECT_EQ(duet::read_hhi_file(user_1, drop).size(), 44);
  EXPECT_EQ(duet::read_hhi_file(user_2, drop).size(), 45);
  const duet::HhiDemonstration d = duet::read_hhi(user_1, user_2, drop);
  EXPECT_EQ(d.user.size(), 44);
  EXPECT_EQ(d.responder.size(), 44);
  EXPECT_EQ(d.user_dropped_lines, 1);
  EXPECT_EQ(d.responder_dropped_lines, 2);
  const duet::HhiDemonstration swapped = duet::read_hhi(user_2, user_1, drop);
  EXPECT_EQ(swapped.user_dropped_lines, 2);
  EXPECT_EQ(swapped.user.frames, d.responder.frames);
}

}  // namespace
}  // namespace hhi_test
