#include <duet/data/arm_mirroring.hpp>
#include <duet/data/manifolds.hpp>

#include <support/support.hpp>

#include <numbers>

namespace data_test {
namespace {

TEST(ManifoldsTest, PointsLieOnTheirSurfaces) {
  const duet::ManifoldSample roll = duet::swiss_roll({.points = 500, .seed = 3});
  for (duet::Index i = 0; i < 500; ++i) {
    const double t = roll.coordinates(0, i);
    EXPECT_NEAR(roll.points(0, i), t * std::cos(t), 1e-12);
    EXPECT_NEAR(roll.points(1, i), roll.coordinates(1, i), 1e-12);
    EXPECT_GE(t, 1.5 * std::numbers::pi);
    EXPECT_LE(t, 4.5 * std::numbers::pi);
  }
  const duet::ManifoldSample s = duet::s_curve({.points = 500, .seed = 4});
  const duet::ManifoldSample bowl = duet::fishbowl({.points = 500, .seed = 5});
  for (duet::Index i = 0; i < 500; ++i) {
    EXPECT_NEAR(s.points(0, i), std::sin(s.coordinates(0, i)), 1e-12);
    EXPECT_NEAR(bowl.points.col(i).norm(), 1.0, 1e-12);
    EXPECT_LE(bowl.points(2, i), 0.8);
  }
}

TEST(ManifoldsTest, SameSeedSameNumbers) {
  EXPECT_EQ(duet::swiss_roll({.seed = 9}).points, duet::swiss_roll({.seed = 9}).points);
  EXPECT_NE(duet::swiss_roll({.seed = 9}).points, duet::swiss_roll({.seed = 10}).points);
  const duet::Matrix clean = duet::s_curve({.points = 50, .seed = 2}).points;
  const duet::Matrix noisy = duet::s_curve({.points = 50, .noise = 0.1, .seed = 2}).points;
  EXPECT_NEAR((noisy - clean).norm() / std::sqrt(150.0), 0.1, 0.03);
  EXPECT_TRUE(support::throws_with([] { (void)duet::fishbowl({.points = 0}); },
                                   {"fishbowl", "ManifoldParams::points is 0"}));
}

TEST(ArmMirroringTest, MatchesTheThesisTake) {
  const duet::Demonstration demo = duet::arm_mirroring();
  EXPECT_EQ(demo.user.size(), 240);
  EXPECT_EQ(demo.user.frame_period, 0.05);
  EXPECT_EQ(demo.user.dimension(), 24);
  EXPECT_EQ(demo.user.channels[11], "r_shoulder_roll");
  EXPECT_EQ(demo.responder.channels[5], "l_shoulder_roll");
  // The user's right arm rises to about 45°, the responder's left arm follows later.
  const double degree = std::numbers::pi / 180.0;
  EXPECT_NEAR(demo.user.frames.row(11).maxCoeff() / degree, 45.0, 3.0);
  EXPECT_NEAR(demo.responder.frames.row(5).maxCoeff() / degree, 45.0, 3.0);
  const auto first_above = [&](const duet::Recording& r, duet::Index channel) {
    for (duet::Index t = 0; t < r.size(); ++t)
      if (r.frames(channel, t) > 20.0 * degree) return t;
    return duet::Index{-1};
  };
  const duet::Index a = first_above(demo.user, 11), b = first_above(demo.responder, 5);
  EXPECT_GT(a, 0);
  EXPECT_NEAR(static_cast<double>(b - a) * 0.05, 0.35, 0.15);  // sway and noise move the crossing
  // Both lower their arms again.
  EXPECT_LT(std::abs(demo.user.frames(11, 239)), 5.0 * degree);
}

TEST(ArmMirroringTest, ParametersShapeTheTake) {
  const duet::Demonstration fast = duet::arm_mirroring({.frames = 0, .speed = 2.0});
  EXPECT_EQ(fast.user.size(), 120);
  const duet::Demonstration clean = duet::arm_mirroring({.noise_degrees = 0.0, .sway_degrees = 0.0});
  EXPECT_EQ(clean.user.frames.row(0).cwiseAbs().maxCoeff(), 0.0);  // head still, no noise
  EXPECT_EQ(duet::arm_mirroring({.seed = 3}).user.frames, duet::arm_mirroring({.seed = 3}).user.frames);
  EXPECT_NE(duet::arm_mirroring({.seed = 3}).user.frames, duet::arm_mirroring({.seed = 4}).user.frames);
  EXPECT_TRUE(support::throws_with([] { (void)duet::arm_mirroring({.speed = -1.0}); },
                                   {"ArmMirroringParams::speed is -1"}));
}

}  // namespace
}  // namespace data_test
