#include <duet/core/recording.hpp>

#include <support/support.hpp>

#include <limits>

namespace recording_test {
namespace {

duet::Demonstration small_demo(duet::Index frames = 10) {
  duet::Demonstration d;
  d.user.frames = support::normal(3, frames, 1);
  d.responder.frames = support::normal(4, frames, 2);
  return d;
}

void learn_check(const std::vector<duet::Demonstration>& demos) { duet::validate(demos); }

TEST(ValidateTest, AcceptsWellFormedDemonstrations) {
  EXPECT_NO_THROW(learn_check({small_demo(), small_demo(7)}));
}

TEST(ValidateTest, RejectsNoDemonstrations) {
  EXPECT_TRUE(support::throws_with([] { learn_check({}); }, {"no demonstrations"}));
}

TEST(ValidateTest, RejectsEmptyDemonstration) {
  EXPECT_TRUE(support::throws_with([] { learn_check({duet::Demonstration{}}); },
                                   {"demonstration 0 user recording", "is empty"}));
}

TEST(ValidateTest, RejectsDifferentFrameCounts) {
  duet::Demonstration d = small_demo();
  d.responder.frames = support::normal(4, 9, 3);
  EXPECT_TRUE(support::throws_with([&] { learn_check({d}); },
                                   {"10 user frames and 9 responder frames"}));
}

TEST(ValidateTest, RejectsDifferentChannelCounts) {
  duet::Demonstration other = small_demo();
  other.user.frames = support::normal(5, 10, 4);
  EXPECT_TRUE(support::throws_with([&] { learn_check({small_demo(), other}); },
                                   {"demonstration 1 user recording has 5 channels",
                                    "expected 3"}));
  duet::Demonstration third = small_demo();
  third.responder.frames = support::normal(2, 10, 4);
  EXPECT_TRUE(support::throws_with([&] { learn_check({small_demo(), third}); },
                                   {"demonstration 1 responder recording has 2 channels"}));
}

TEST(ValidateTest, RejectsNonFiniteFrames) {
  duet::Demonstration d = small_demo();
  d.user.frames(1, 4) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_TRUE(support::throws_with([&] { learn_check({d}); }, {"NaN or Inf in frame 4"}));
  d = small_demo();
  d.responder.frames(0, 6) = std::numeric_limits<double>::infinity();
  EXPECT_TRUE(support::throws_with([&] { learn_check({d}); },
                                   {"responder recording holds NaN or Inf in frame 6"}));
}

TEST(ValidateTest, RejectsBadChannelNamesAndPeriod) {
  duet::Demonstration d = small_demo();
  d.user.channels = {"a", "b"};
  EXPECT_TRUE(support::throws_with([&] { learn_check({d}); }, {"names 2 channels"}));
  d = small_demo();
  d.user.frame_period = 0.0;
  EXPECT_TRUE(support::throws_with([&] { learn_check({d}); }, {"frame period 0"}));
  d = small_demo();
  d.user.layout = duet::ChannelLayout::XyzTriples;
  d.user.frames = support::normal(4, 10, 1);
  EXPECT_TRUE(support::throws_with([&] { learn_check({d}); }, {"multiple of 3"}));
}

TEST(RetimeTest, KeepsEndpointsAndScalesLength) {
  duet::Recording r;
  r.frames = duet::Matrix(1, 11);
  for (duet::Index t = 0; t < 11; ++t) r.frames(0, t) = static_cast<double>(t * t);
  const duet::Recording fast = duet::retime(r, 2.0);
  ASSERT_EQ(fast.size(), 6);
  EXPECT_EQ(fast.frames(0, 0), 0.0);
  EXPECT_EQ(fast.frames(0, 5), 100.0);
  EXPECT_DOUBLE_EQ(fast.frames(0, 1), 4.0);  // source frame 2 exactly
  const duet::Recording slow = duet::retime(r, 0.5);
  ASSERT_EQ(slow.size(), 21);
  EXPECT_DOUBLE_EQ(slow.frames(0, 1), 0.5);  // halfway between frames 0 and 1
  EXPECT_EQ(slow.frames(0, 20), 100.0);
  EXPECT_TRUE(support::throws_with([&] { (void)duet::retime(r, 0.0); }, {"speed is 0"}));
}

}  // namespace
}  // namespace recording_test
