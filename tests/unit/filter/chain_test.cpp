// Every filter of the library together: whatever the chain, the result stays within the
// robot's limits and leaves excluded channels exactly as recorded.
#include <duet/data/defense.hpp>
#include <duet/filter/anticipation.hpp>
#include <duet/filter/arcs.hpp>
#include <duet/filter/denoise.hpp>
#include <duet/filter/emotions.hpp>
#include <duet/filter/filter.hpp>
#include <duet/filter/joint_limits.hpp>
#include <duet/filter/secondary_action.hpp>
#include <duet/filter/smoothing.hpp>
#include <duet/robot/joint_map.hpp>

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdint>
#include <numeric>
#include <random>
#include <string>
#include <vector>

namespace chain_test {
namespace {

using duet::AnyTrajectoryFilter;
using duet::Index;
using duet::JointMap;
using duet::Recording;

// The library's seven trajectory filters on one body.
std::vector<std::pair<std::string, AnyTrajectoryFilter>> every_filter(const JointMap& body,
                                                                      const Recording& source) {
  return {{"happiness", duet::Happiness{{.body = body}}},
          {"sadness", duet::Sadness{{.body = body}}},
          {"anger", duet::Anger{{.body = body, .factor = 2.0}}},
          {"denoise", duet::Denoise{{.body = body}}},
          {"arcs", duet::Arcs{{.body = body}}},
          {"anticipation", duet::Anticipation{{.body = body, .amount = 1.0}}},
          {"secondary action",
           duet::SecondaryAction{{.body = body,
                                  .source = source,
                                  .roles = {duet::Role::LeftShoulderPitch,
                                            duet::Role::RightKneePitch},
                                  .influence = 0.5}}}};
}

TEST(FilterChainTest, EveryChainStaysWithinTheLimitsAndKeepsExcludedJoints) {
  const duet::Demonstration take = duet::defense({.seed = 3});
  const duet::Demonstration other = duet::defense({.seed = 4});
  JointMap body = duet::nao_joint_map();
  // Excluded: a head joint, an arm joint and a leg joint, which every emotion touches.
  for (const char* joint : {"HeadPitch", "LShoulderRoll", "RKneePitch"})
    body.exclude(duet::nao_joint_index(joint));
  ASSERT_EQ(body.limit_violations(take.responder.frames), 0);  // the recording is within
  const auto filters = every_filter(body, other.responder);
  std::mt19937_64 rng(11);
  std::vector<std::size_t> order(filters.size());
  std::iota(order.begin(), order.end(), std::size_t{0});
  // Forty random orders and lengths (1 to 7 stages), each with the frame filters run offline
  // after it as a robot would (velocity limits at the take's frame rate).
  for (int trial = 0; trial < 40; ++trial) {
    std::shuffle(order.begin(), order.end(), rng);
    const std::size_t length = 1 + static_cast<std::size_t>(trial) % filters.size();
    AnyTrajectoryFilter chain = filters[order[0]].second;
    std::string names = filters[order[0]].first;
    for (std::size_t i = 1; i < length; ++i) {
      chain = chain | filters[order[i]].second;
      names += " | " + filters[order[i]].first;
    }
    const Recording shaped = chain.apply(take.responder);
    ASSERT_EQ(shaped.size(), take.responder.size()) << names;
    EXPECT_EQ(body.limit_violations(shaped.frames), 0) << names;
    for (Index c = 0; c < body.size(); ++c) {
      if (!body.excluded(c)) continue;
      EXPECT_EQ(shaped.frames.row(c), take.responder.frames.row(c))
          << names << ": channel " << body.channels()[static_cast<std::size_t>(c)];
    }
    const Recording live = duet::filter_trajectory(
        duet::OneEuro{{.rate_hz = 1.0 / take.responder.frame_period, .min_cutoff_hz = 2.0}} |
            duet::JointLimits{{.body = body, .frame_period = take.responder.frame_period}},
        shaped);
    EXPECT_EQ(body.limit_violations(live.frames), 0) << names;
  }
}

TEST(FilterChainTest, TheSameChainOnTheKinectSkeletonStaysWithinItsLimits) {
  const duet::Demonstration take = duet::defense({.seed = 5});
  JointMap body = duet::kinect_joint_map();
  body.exclude(duet::Role::HeadYaw);
  const auto filters = every_filter(body, duet::defense({.seed = 6}).user);
  AnyTrajectoryFilter chain;
  for (const auto& [name, filter] : filters) chain = chain | filter;
  const Recording shaped = chain.apply(take.user);
  EXPECT_EQ(body.limit_violations(shaped.frames), 0);
  const Index yaw = body.channel_index("head_yaw");
  EXPECT_EQ(shaped.frames.row(yaw), take.user.frames.row(yaw));
  EXPECT_GT((shaped.frames - take.user.frames).cwiseAbs().maxCoeff(), 0.05);  // it did act
}

}  // namespace
}  // namespace chain_test
