// The body-frame transform: closed-form frames, invariance to moving the person, the round
// trip, errors, the live path's allocations, and what it does to the real HHI data (read
// from DUET_DATA; see tests/support/reference_data.hpp).
//
// The allocation test needs EIGEN_RUNTIME_NO_MALLOC for the whole executable (an ODR matter);
// without it, it skips. Standalone:
//   g++ -std=c++20 -O2 -DEIGEN_RUNTIME_NO_MALLOC -Iinclude -Itests -isystem /usr/include/eigen3
//       tests/unit/filter/body_frame_test.cpp -lgtest_main -lgtest -pthread

#include <duet/filter/body_frame.hpp>
#include <duet/io/hhi.hpp>

#include <support/reference_data.hpp>
#include <support/support.hpp>

#include <Eigen/Geometry>

#include <cmath>
#include <cstdio>
#include <map>
#include <numbers>
#include <utility>
#include <vector>

namespace body_frame_test {
namespace {

using duet::BodyFrameParams;
using duet::Index;
using duet::Matrix;
using duet::Recording;
using duet::Vector;
using Eigen::Vector3d;

// A rotation by `angle` about the unit axis `axis`.
Eigen::Matrix3d rotation(double angle, const Vector3d& axis) {
  return Eigen::AngleAxisd(angle, axis.normalized()).toRotationMatrix();
}

// An xyz recording of the given frames with 24 channels.
Recording xyz(const Matrix& frames) {
  Recording r;
  r.frames = frames;
  r.layout = duet::ChannelLayout::XyzTriples;
  r.frame_period = 1.0 / 30.0;
  return r;
}

// Moves every joint of every frame: world' = offset + factor · rotation · world.
Matrix moved(const Matrix& frames, const Eigen::Matrix3d& r, const Vector3d& offset,
             double factor) {
  Matrix out(frames.rows(), frames.cols());
  for (Index t = 0; t < frames.cols(); ++t)
    for (Index j = 0; j + 2 < frames.rows(); j += 3)
      out.col(t).segment<3>(j) = offset + factor * (r * frames.col(t).segment<3>(j));
  return out;
}

// A random person of 8 joints per frame around a torso, shoulders ~0.3 apart, in metres.
Matrix random_people(Index frames, std::uint64_t seed) {
  Matrix m = 0.2 * support::normal(24, frames, seed);
  for (Index t = 0; t < frames; ++t) {
    m.col(t).segment<3>(6) += Vector3d(-0.15, 0.16, 0.0);  // right shoulder
    m.col(t).segment<3>(9) += Vector3d(0.15, 0.16, 0.0);   // left shoulder
  }
  return m;
}

TEST(BodyFrameTest, AKnownPoseComesBackFromAnyYawAndPlace) {
  // In its own frame: torso at 0, the shoulders tilted (left 10 mm higher) but level in z, as
  // the frame's definition makes them: left − right = (300, 10, 0), a horizontal x part.
  Matrix local(24, 1);
  local.col(0) << 0, 0, 0,  // torso
      10, 376, -20,         // head
      -148, 158, 12,        // right shoulder
      152, 168, 12,         // left shoulder
      -160, -90, 40, 170, -80, 30, -150, -320, 90, 160, -300, 60;
  for (const double yaw : {0.0, 0.3, 2.0, std::numbers::pi, -1.2}) {
    const Eigen::Matrix3d r = rotation(yaw, Vector3d::UnitY());
    const Vector3d offset(-450.0, 120.0, 1500.0);
    const Recording world = xyz(moved(local, r, offset, 1.0));
    const auto [body, frames] = duet::to_body_frame(world);
    // Errors are rounding of ~1500 mm coordinates through two 3×3 products: 1e-10 mm is
    // 10^3 times that (eps · 1500 ≈ 3e-13).
    EXPECT_MATRIX_NEAR(body.frames, local, 0.0, 1e-10);
    const duet::BodyFrame f = frames.frame(0);
    EXPECT_MATRIX_NEAR(f.axes, r, 0.0, 1e-14);  // the frame's axes are the yaw's columns
    EXPECT_MATRIX_NEAR(f.origin, offset, 0.0, 1e-12);
    EXPECT_NEAR(f.axes.determinant(), 1.0, 1e-15);
    EXPECT_EQ(f.scale, 1.0);
    EXPECT_EQ(body.channels, world.channels);
    EXPECT_EQ(body.frame_period, world.frame_period);
  }
  // With scale, the shoulder width |(300, 10, 0)| is the unit.
  const auto [scaled, frames] = duet::to_body_frame(xyz(local), {.scale = true});
  EXPECT_NEAR(frames.scales[0], std::sqrt(300.0 * 300.0 + 10.0 * 10.0), 1e-12);
  EXPECT_MATRIX_NEAR(scaled.frames, local / frames.scales[0], 0.0, 1e-15);
}

TEST(BodyFrameTest, OtherUpVectorsAndJointsWork) {
  // z-up data with the joints in another order: the same person, rotated so +y becomes +z.
  const Matrix people = random_people(20, 7);
  const Eigen::Matrix3d y_to_z = rotation(std::numbers::pi / 2, Vector3d::UnitX());
  Matrix z_up = moved(people, y_to_z, Vector3d::Zero(), 1.0);
  // Swap joints 0 and 5 so the torso is joint 5.
  for (Index t = 0; t < z_up.cols(); ++t) {
    const Vector3d a = z_up.col(t).segment<3>(0);
    z_up.col(t).segment<3>(0) = z_up.col(t).segment<3>(15);
    z_up.col(t).segment<3>(15) = a;
  }
  const BodyFrameParams y_params{};
  const BodyFrameParams z_params{
      .joints = {.torso = 5, .left_shoulder = 3, .right_shoulder = 2, .up = {0.0, 0.0, 2.5}}};
  const Matrix by_y = duet::to_body_frame(xyz(people), y_params).first.frames;
  Matrix by_z = duet::to_body_frame(xyz(z_up), z_params).first.frames;
  for (Index t = 0; t < by_z.cols(); ++t) {  // undo the swap
    const Vector3d a = by_z.col(t).segment<3>(0);
    by_z.col(t).segment<3>(0) = by_z.col(t).segment<3>(15);
    by_z.col(t).segment<3>(15) = a;
  }
  // Unit-size coordinates: rounding of the 90° rotation and two products, ~1e-15.
  EXPECT_MATRIX_NEAR(by_z, by_y, 0.0, 1e-13);
}

TEST(BodyFrameTest, MovingThePersonRigidlyChangesNothing) {
  for (const std::uint64_t seed : support::seeds) {
    const Matrix people = random_people(50, seed);
    const Matrix yawed = moved(people, rotation(0.9 + static_cast<double>(seed), Vector3d::UnitY()),
                               Vector3d(3.0, -1.0, 7.0), 1.0);
    const Matrix grown =
        moved(people, rotation(-2.5, Vector3d::UnitY()), Vector3d(-4.0, 0.5, 2.0), 1.7);
    const Matrix base = duet::to_body_frame(xyz(people)).first.frames;
    const Matrix base_scaled = duet::to_body_frame(xyz(people), {.scale = true}).first.frames;
    // Unit-size coordinates, offsets up to 7: rounding ~ 7 · eps · a few = 1e-14.
    EXPECT_MATRIX_NEAR(duet::to_body_frame(xyz(yawed)).first.frames, base, 0.0, 1e-13)
        << "seed " << seed;
    EXPECT_MATRIX_NEAR(duet::to_body_frame(xyz(grown), {.scale = true}).first.frames, base_scaled,
                       0.0, 1e-13)
        << "seed " << seed;
    // Without scale, a grown person is simply 1.7 times larger in the body frame.
    EXPECT_MATRIX_NEAR(duet::to_body_frame(xyz(grown)).first.frames, 1.7 * base, 0.0, 1e-13)
        << "seed " << seed;
    // A tilt (rotation about a horizontal axis) is not a symmetry: the test can fail.
    const Matrix tilted = moved(people, rotation(0.3, Vector3d::UnitX()), Vector3d::Zero(), 1.0);
    EXPECT_GT((duet::to_body_frame(xyz(tilted)).first.frames - base).cwiseAbs().maxCoeff(), 0.01);
  }
}

TEST(BodyFrameTest, RoundTripOnRandomData) {
  for (const std::uint64_t seed : support::seeds) {
    const Recording world = xyz(1000.0 * random_people(200, seed));  // millimetres
    for (const bool scale : {false, true}) {
      const auto [body, frames] = duet::to_body_frame(world, {.scale = scale});
      const Recording back = duet::from_body_frame(body, frames);
      // Coordinates ~1000 mm through two 3×3 products and a division: ~1e-13 mm.
      EXPECT_MATRIX_NEAR(back.frames, world.frames, 0.0, 1e-9) << "seed " << seed;
      EXPECT_LT((back.frames - world.frames).cwiseAbs().maxCoeff(), 1e-11) << "seed " << seed;
    }
  }
}

TEST(BodyFrameTest, ADemonstrationPutsEachPersonInTheirOwnFrame) {
  const Recording user = xyz(random_people(30, 1));
  const Recording responder = xyz(random_people(30, 2));
  const duet::Demonstration local = duet::to_body_frame(duet::Demonstration{user, responder},
                                                        {.scale = true});
  EXPECT_EQ(local.user.frames, duet::to_body_frame(user, {.scale = true}).first.frames);
  EXPECT_EQ(local.responder.frames, duet::to_body_frame(responder, {.scale = true}).first.frames);
  EXPECT_NE(local.user.frames, local.responder.frames);
  EXPECT_TRUE(support::throws_with(
      [&] { (void)duet::to_body_frame(duet::Demonstration{user, Recording{}}); },
      {"to_body_frame", "empty"}));
}

TEST(BodyFrameTest, RejectsBadRecordingsJointsAndDegenerateFrames) {
  const Matrix people = random_people(10, 3);
  Recording scalars = xyz(people);
  scalars.layout = duet::ChannelLayout::Scalars;
  EXPECT_TRUE(support::throws_with(
      [&] { (void)duet::to_body_frame(scalars); },
      {"to_body_frame", "layout ChannelLayout::Scalars", "expected ChannelLayout::XyzTriples"}));
  EXPECT_TRUE(support::throws_with([&] { (void)duet::to_body_frame(xyz(Matrix(7, 3).setOnes())); },
                                   {"to_body_frame", "7 channels (expected a multiple of 3)"}));
  EXPECT_TRUE(support::throws_with(
      [&] { (void)duet::to_body_frame(xyz(people), {.joints = {.torso = 8}}); },
      {"to_body_frame",
       "BodyFrameJoints::torso is 8 (expected a joint index in [0, 8) for 24 "
       "channels)"}));
  EXPECT_TRUE(support::throws_with(
      [&] { (void)duet::to_body_frame(xyz(people), {.joints = {.left_shoulder = -1}}); },
      {"BodyFrameJoints::left_shoulder is -1"}));
  EXPECT_TRUE(support::throws_with(
      [&] { duet::validate_body_frame({.joints = {.left_shoulder = 2, .right_shoulder = 2}}, 24); },
      {"validate_body_frame", "left_shoulder and right_shoulder are both 2"}));
  EXPECT_TRUE(support::throws_with(
      [&] {
        duet::validate_body_frame({.joints = {.up = {0.0, 0.0, 0.0}}}, 24);
      },
      {"BodyFrameJoints::up is (0, 0, 0) (expected a finite, non-zero direction)"}));
  EXPECT_TRUE(support::throws_with([&] { duet::validate_body_frame({}, 0); },
                                   {"0 channels (expected a positive multiple of 3"}));
  Matrix coincident = people;
  coincident.col(5).segment<3>(9) = coincident.col(5).segment<3>(6);
  EXPECT_TRUE(support::throws_with([&] { (void)duet::to_body_frame(xyz(coincident)); },
                                   {"frame 5 has no body frame: the shoulders (joints 3 and 2) "
                                    "coincide"}));
  Matrix vertical = people;
  vertical.col(2).segment<3>(9) = vertical.col(2).segment<3>(6) + Vector3d(0.0, 0.3, 0.0);
  EXPECT_TRUE(support::throws_with([&] { (void)duet::to_body_frame(xyz(vertical)); },
                                   {"frame 2 has no body frame: the shoulder line (joints 3 and "
                                    "2) is parallel to up (0, 1, 0)"}));
  // Almost vertical (1e-6 rad off) is still a frame.
  vertical.col(2).segment<3>(9) = vertical.col(2).segment<3>(6) + Vector3d(3e-7, 0.3, 0.0);
  EXPECT_NO_THROW((void)duet::to_body_frame(xyz(vertical)));

  // Not a structured binding: clang 14 cannot capture those in lambdas.
  const std::pair<Recording, duet::BodyFrames> result = duet::to_body_frame(xyz(people));
  const Recording& body = result.first;
  const duet::BodyFrames& frames = result.second;
  duet::BodyFrames short_frames = frames;
  short_frames.scales.conservativeResize(9);
  EXPECT_TRUE(support::throws_with([&] { (void)duet::from_body_frame(body, short_frames); },
                                   {"from_body_frame", "9 scales (expected 3×10, 9×10 and 10"}));
  duet::BodyFrames zero_scale = frames;
  zero_scale.scales[4] = 0.0;
  EXPECT_TRUE(support::throws_with([&] { (void)duet::from_body_frame(body, zero_scale); },
                                   {"frames.scales[4] is 0 (expected a positive, finite scale)"}));
  duet::BodyFrames nan_axes = frames;
  nan_axes.axes(3, 6) = std::nan("");
  EXPECT_TRUE(support::throws_with([&] { (void)duet::from_body_frame(body, nan_axes); },
                                   {"frames hold NaN or Inf in frame 6"}));
}

TEST(BodyFrameTest, TheLiveFrameMatchesTheRecordingAndReportsDegenerateFrames) {
  const Recording world = xyz(1000.0 * random_people(30, 11));
  const BodyFrameParams params{.scale = true};
  duet::validate_body_frame(params, world.dimension());
  const auto [body, frames] = duet::to_body_frame(world, params);
  Vector local(24), back(24), in_place(24);
  for (Index t = 0; t < world.size(); ++t) {
    ASSERT_TRUE(duet::to_body_frame(world.frames.col(t), local, params));
    EXPECT_EQ(local, body.frames.col(t));  // the same arithmetic, bit for bit
    in_place = world.frames.col(t);
    ASSERT_TRUE(duet::to_body_frame(in_place, in_place, params));  // may alias
    EXPECT_EQ(in_place, local);
    duet::from_body_frame(local, back, frames.frame(t));
    EXPECT_MATRIX_NEAR(back, world.frames.col(t), 0.0, 1e-9);
  }
  // A degenerate or non-finite frame returns false and leaves the output alone.
  Vector bad = world.frames.col(0);
  bad.segment<3>(9) = bad.segment<3>(6);
  local.setConstant(42.0);
  EXPECT_FALSE(duet::to_body_frame(bad, local, params));
  EXPECT_TRUE((local.array() == 42.0).all());
  bad = world.frames.col(0);
  bad[1] = std::nan("");
  EXPECT_FALSE(duet::to_body_frame(bad, local, params));
  EXPECT_TRUE((local.array() == 42.0).all());
  duet::BodyFrame f;
  EXPECT_FALSE(duet::body_frame(bad, params, f));
  EXPECT_EQ(f.scale, 1.0);  // untouched default
  // A NaN elsewhere than the torso and shoulders still has a frame; the NaN spreads over its
  // own joint (channels 18–20, joint 6) by the rotation, and no further.
  bad = world.frames.col(0);
  bad[20] = std::nan("");
  EXPECT_TRUE(duet::to_body_frame(bad, local, params));
  EXPECT_TRUE(local.segment<3>(18).array().isNaN().all());
  EXPECT_TRUE(local.head<18>().allFinite() && local.tail<3>().allFinite());
}

TEST(BodyFrameTest, TheLivePathAllocatesNothing) {
#ifndef EIGEN_RUNTIME_NO_MALLOC
  GTEST_SKIP() << "build with -DEIGEN_RUNTIME_NO_MALLOC (for the whole executable) to check";
#else
  const Recording world = xyz(1000.0 * random_people(30, 12));
  const BodyFrameParams params{.scale = true};
  Vector local(24), back(24);
  duet::BodyFrame frame;
  bool all = true;
  double checksum = 0.0;
  Eigen::internal::set_is_malloc_allowed(false);  // any Eigen heap use now asserts
  for (Index t = 0; t < world.size(); ++t) {
    all = duet::to_body_frame(world.frames.col(t), local, params) && all;
    all = duet::body_frame(world.frames.col(t), params, frame) && all;
    duet::from_body_frame(local, back, frame);
    duet::to_body_frame(back, local, frame);
    checksum += back[0];
  }
  Eigen::internal::set_is_malloc_allowed(true);
  EXPECT_TRUE(all);
  EXPECT_NEAR(checksum, world.frames.row(0).sum(), 1e-9);
#endif
}

// ---- The real data ---------------------------------------------------------------------

struct HhiPeople {
  std::vector<duet::HhiRecording> recordings;
  std::vector<duet::HhiDemonstration> demos;  // user_1 → user_2, the truncated one trimmed
};

HhiPeople read_all(const std::filesystem::path& folder) {
  HhiPeople p;
  p.recordings = duet::hhi_catalogue(folder);
  for (const duet::HhiRecording& r : p.recordings)
    p.demos.push_back(duet::read_hhi(r, duet::HhiDirection::User1ToUser2,
                                     {.truncated = duet::HhiTruncated::Drop}));
  return p;
}

TEST(BodyFrameHhi, RoundTripAndGeometryOnEveryRecording) {
  const std::filesystem::path folder = support::reference_data("hhi/data4");
  DUET_REQUIRE_REFERENCE_DATA(folder);
  const HhiPeople hhi = read_all(folder);
  double round_trip = 0.0, round_trip_scaled = 0.0, torso = 0.0, depth = 0.0, unequal = 0.0;
  double asymmetry = 0.0, behind = 0.0, narrowest = 1e9;
  Index frames = 0;
  for (std::size_t i = 0; i < hhi.demos.size(); ++i) {
    const duet::HhiDemonstration& d = hhi.demos[i];
    for (const bool first : {true, false}) {
      const Recording& me = first ? d.user : d.responder;
      const Recording& partner = first ? d.responder : d.user;
      const auto [body, f] = duet::to_body_frame(me);
      const auto [scaled, g] = duet::to_body_frame(me, {.scale = true});
      round_trip = std::max(
          round_trip, (duet::from_body_frame(body, f).frames - me.frames).cwiseAbs().maxCoeff());
      round_trip_scaled =
          std::max(round_trip_scaled,
                   (duet::from_body_frame(scaled, g).frames - me.frames).cwiseAbs().maxCoeff());
      for (Index t = 0; t < me.size(); ++t) {
        const Vector3d right = body.frames.col(t).segment<3>(6);
        const Vector3d left = body.frames.col(t).segment<3>(9);
        torso = std::max(torso, body.frames.col(t).head<3>().cwiseAbs().maxCoeff());
        depth = std::max(depth, std::abs(left.z() - right.z()));
        unequal = std::max(unequal, std::abs(left.norm() - right.norm()));
        // left − right points along +x: its x part is the horizontal span, > 0.
        EXPECT_GT(left.x() - right.x(), 0.0) << hhi.recordings[i].name() << " frame " << t;
        narrowest = std::min(narrowest, left.x() - right.x());
        asymmetry += std::abs(left.x() + right.x());
        // Does z point to the partner? (cosine between z and the direction to their torso)
        const Vector3d to_partner =
            (partner.frames.col(t).head<3>() - me.frames.col(t).head<3>()).normalized();
        behind += f.frame(t).axes.col(2).dot(to_partner) < 0.0;
        ++frames;
      }
    }
  }
  // Round trip: ~1500 mm coordinates through two 3×3 products, ~1e-13 mm (measured 2.8e-13).
  EXPECT_LT(round_trip, 1e-9);
  EXPECT_LT(round_trip_scaled, 1e-9);
  EXPECT_EQ(torso, 0.0);  // p − p is exactly 0, and so is every product of it
  // The shoulders share z by construction: their difference has no part along z = x × up.
  // Measured 3.2e-14 mm: rounding of ~300 mm vectors.
  EXPECT_LT(depth, 1e-10);
  // Equidistant in the world (see hhi_test.cpp: at most 1.58e-3 mm), so in the body frame.
  EXPECT_LT(unequal, 4e-3);
  // In the HHI data z = x × up points away from the partner in 99.4% of the frames (measured):
  // the sensor frame is mirrored, as the README infers if joint 2 is the right shoulder.
  // Bound: more than 95%.
  EXPECT_GT(behind / static_cast<double>(frames), 0.95);
  std::printf(
      "[ measured ] body frame on %lld HHI frames (both people): round trip %.2e mm "
      "(scaled %.2e mm), |z_left − z_right| ≤ %.2e mm, ||left| − |right|| ≤ %.2e mm, "
      "horizontal shoulder span ≥ %.1f mm, mean |x_left + x_right| %.1f mm, z behind the person in "
      "%.1f%% of frames\n",
      static_cast<long long>(frames), round_trip, round_trip_scaled, depth, unequal, narrowest,
      asymmetry / static_cast<double>(frames), 100.0 * behind / static_cast<double>(frames));
}

TEST(BodyFrameHhi, PairOneStopsStandingOut) {
  const std::filesystem::path folder = support::reference_data("hhi/data4");
  DUET_REQUIRE_REFERENCE_DATA(folder);
  const HhiPeople hhi = read_all(folder);
  // Mean pose of user_1 per pair, in the world and in the body frame, over all recordings.
  std::map<int, Vector> world_sum, body_sum;
  std::map<int, double> count;
  double torso_world = 0.0, torso_body = 0.0, joints_world = 0.0, joints_body = 0.0;
  Index frames = 0;
  for (std::size_t i = 0; i < hhi.demos.size(); ++i) {
    const duet::HhiDemonstration& d = hhi.demos[i];
    const int pair = hhi.recordings[i].pair;
    const Recording body_1 = duet::to_body_frame(d.user).first;
    const Recording body_2 = duet::to_body_frame(d.responder).first;
    if (!world_sum.count(pair)) world_sum[pair] = body_sum[pair] = Vector::Zero(24);
    world_sum[pair] += d.user.frames.rowwise().sum();
    body_sum[pair] += body_1.frames.rowwise().sum();
    count[pair] += static_cast<double>(d.user.size());
    for (Index t = 0; t < d.user.size(); ++t) {
      torso_world += (d.user.frames.col(t).head<3>() - d.responder.frames.col(t).head<3>()).norm();
      torso_body += (body_1.frames.col(t).head<3>() - body_2.frames.col(t).head<3>()).norm();
      for (Index j = 0; j < 24; j += 3) {
        joints_world +=
            (d.user.frames.col(t).segment<3>(j) - d.responder.frames.col(t).segment<3>(j)).norm();
        joints_body +=
            (body_1.frames.col(t).segment<3>(j) - body_2.frames.col(t).segment<3>(j)).norm();
      }
      ++frames;
    }
  }
  // Distance of each pair's mean pose from the mean of the other pairs' mean poses: the RMS
  // over the 8 joints of the joint-to-joint distance, in mm.
  const auto standing_out = [&](const std::map<int, Vector>& sums) {
    std::map<int, double> out;
    for (const auto& [p, sum] : sums) {
      Vector rest = Vector::Zero(24);
      double others = 0.0;
      for (const auto& [q, other] : sums)
        if (q != p) {
          rest += other / count[q];
          others += 1.0;
        }
      rest /= others;
      const Vector diff = sum / count[p] - rest;
      double squares = 0.0;
      for (Index j = 0; j < 24; j += 3) squares += diff.segment<3>(j).squaredNorm();
      out[p] = std::sqrt(squares / 8.0);
    }
    return out;
  };
  const std::map<int, double> world = standing_out(world_sum);
  const std::map<int, double> body = standing_out(body_sum);
  ASSERT_EQ(world.size(), 5u);  // pairs 0–4
  double world_others = 0.0, body_others = 0.0;
  for (int p : {0, 2, 3, 4}) {
    world_others = std::max(world_others, world.at(p));
    body_others = std::max(body_others, body.at(p));
  }
  // Measured: world, pair 1 942 mm vs at most 420 mm for the others (it stands on the other
  // side); body frame, pair 1 135 mm vs at most 168 mm. Bounds: in the world pair 1 stands
  // out by more than 2× (measured 2.24×); in the body frame it is within the others' range.
  EXPECT_GT(world.at(1), 2.0 * world_others);
  EXPECT_LT(body.at(1), body_others);
  EXPECT_GT(world.at(1), 5.0 * body.at(1));  // measured 7.0×
  EXPECT_EQ(torso_body, 0.0);                // both torsos sit at their own origin
  std::printf(
      "[ measured ] HHI user_1 vs user_2: mean torso distance %.1f mm in the world, %.1f "
      "in the body frames; mean joint distance %.1f mm vs %.1f mm\n",
      torso_world / static_cast<double>(frames), torso_body / static_cast<double>(frames),
      joints_world / static_cast<double>(8 * frames),
      joints_body / static_cast<double>(8 * frames));
  for (const auto& [p, w] : world)
    std::printf(
        "[ measured ] pair %d's mean user_1 pose is %.1f mm (RMS over joints) from the "
        "other pairs' in the world, %.1f mm in the body frame\n",
        p, w, body.at(p));
}

}  // namespace
}  // namespace body_frame_test
