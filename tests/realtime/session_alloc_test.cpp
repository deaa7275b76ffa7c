// Session::step allocates nothing: every global operator new is counted, and Eigen's
// no-malloc switch is set while the steps run (EIGEN_RUNTIME_NO_MALLOC is defined for this
// executable by CMake).
#include <duet/duet.hpp>
#include <duet/filter/joint_limits.hpp>
#include <duet/filter/smoothing.hpp>

#include <support/counting_new.hpp>
#include <support/no_alloc_scope.hpp>
#include <support/projection_free_pca.hpp>

#include <gtest/gtest.h>

#include <atomic>
#include <cstdlib>
#include <limits>
#include <new>

namespace {

constexpr duet::Index steps = 100000;

// Drives `steps` frames through a session: a user recording replayed back and forth, with a
// NaN frame, a wrong-sized frame and a reset now and then, all inside the no-alloc scope.
template <class Model>
long allocations_of_steps(const Model& model, const duet::SessionParams& params) {
  const duet::Demonstration demo = duet::arm_mirroring({.seed = 5});
  auto session = model.session(params);
  duet::Vector out(model.responder_dimension());
  duet::Vector nan_frame = demo.user.frames.col(0);
  nan_frame[2] = std::numeric_limits<double>::quiet_NaN();
  const duet::Vector short_frame = demo.user.frames.col(0).head(3);
  const duet::Index frames = demo.user.size();
  long ok = 0;
  support::NoAllocScope scope;
  for (duet::Index i = 0; i < steps; ++i) {
    const duet::Index cycle = i % (2 * frames);
    const duet::Index t = cycle < frames ? cycle : 2 * frames - 1 - cycle;
    if (i % 997 == 0) (void)session.step(nan_frame, out);
    if (i % 1009 == 0) (void)session.step(short_frame, out);
    if (i % 5003 == 0) session.reset();
    ok += session.step(demo.user.frames.col(t), out).ok() ? 1 : 0;
  }
  const long made = scope.allocations();
  EXPECT_EQ(ok, steps);
  return made;
}

TEST(RealTime, PcaWindowedLinearKnnStepDoesNotAllocate) {
  duet::InteractionModel model{duet::Pca{{.dimension = 6}},
                               duet::Windowed<duet::Linear>{{.window = 10}},
                               duet::KnnExpander{{.k = 8}}};
  model.learn(duet::arm_mirroring());
  EXPECT_EQ(allocations_of_steps(model, {}), 0);
}

TEST(RealTime, SmoothedStepDoesNotAllocate) {
  duet::InteractionModel model{duet::Pca{}, duet::Windowed<duet::Linear>{{.window = 4}},
                               duet::KnnExpander{{.cache = 0}}};
  model.learn(duet::arm_mirroring());
  EXPECT_EQ(allocations_of_steps(model, {.smoothing = 16}), 0);
}

// A reducer without its own projection, so the session projects through the neighbour
// projector's brute-force scan over the 24-channel frames.
TEST(RealTime, NeighborProjectorStepDoesNotAllocate) {
  duet::InteractionModel<support::ProjectionFreePca, duet::Windowed<duet::Linear>, duet::KnnExpander,
                         duet::Pca>
      model{support::ProjectionFreePca{}, duet::Windowed<duet::Linear>{{.window = 3}},
            duet::KnnExpander{}, duet::Pca{}};
  model.learn(duet::arm_mirroring());
  EXPECT_EQ(allocations_of_steps(model, {.smoothing = 4}), 0);
}

// The nonlinear reducers have no projection of their own either: each user frame reaches
// their posture space through the neighbour projector.
TEST(RealTime, IsomapAndLleUserSideStepsDoNotAllocate) {
  duet::InteractionModel<duet::Isomap, duet::Windowed<duet::Linear>, duet::KnnExpander, duet::Pca>
      isomap{duet::Isomap{{.k = 10, .dimension = 2}}, duet::Windowed<duet::Linear>{{.window = 10}},
             duet::KnnExpander{}, duet::Pca{}};
  isomap.learn(duet::arm_mirroring());
  EXPECT_EQ(allocations_of_steps(isomap, {}), 0);
  duet::InteractionModel<duet::Lle, duet::Windowed<duet::Linear>, duet::KnnExpander, duet::Pca>
      lle{duet::Lle{{.k = 12, .dimension = 2}}, duet::Windowed<duet::Linear>{{.window = 10}},
          duet::KnnExpander{}, duet::Pca{}};
  lle.learn(duet::arm_mirroring());
  EXPECT_EQ(allocations_of_steps(lle, {.smoothing = 4}), 0);
}

// The nonlinear mappers keep everything a step needs in their State: the network's
// activations, the reservoir and its scratch, the window ring.
TEST(RealTime, MlpAndEsnStepsDoNotAllocate) {
  duet::InteractionModel mlp{duet::Pca{{.dimension = 6}},
                             duet::Windowed<duet::Mlp>{{.window = 10},
                                                       duet::Mlp{{.hidden = {16, 8}, .max_epochs = 30}}},
                             duet::KnnExpander{{.k = 8}}};
  mlp.learn(duet::arm_mirroring());
  EXPECT_EQ(allocations_of_steps(mlp, {}), 0);
  duet::InteractionModel esn{duet::Pca{{.dimension = 6}},
                             duet::Esn{{.reservoir = 100, .search = {.candidates = 4}}},
                             duet::KnnExpander{{.k = 8}}};
  esn.learn(duet::arm_mirroring());
  EXPECT_EQ(allocations_of_steps(esn, {.smoothing = 4}), 0);
  duet::InteractionModel windowed_esn{duet::Pca{{.dimension = 6}},
                                      duet::Windowed<duet::Esn>{{.window = 10},
                                                                duet::Esn{{.reservoir = 50}}},
                                      duet::KnnExpander{{.k = 8}}};
  windowed_esn.learn(duet::arm_mirroring());
  EXPECT_EQ(allocations_of_steps(windowed_esn, {}), 0);
}

TEST(RealTime, HighDimensionalExpanderDoesNotAllocate) {
  // A posture space above the kd-tree bound of 16 dimensions: the brute-force path.
  duet::InteractionModel model{duet::Pca{{.dimension = 18}},
                               duet::Windowed<duet::Linear>{{.window = 2}},
                               duet::KnnExpander{}};
  model.learn(duet::arm_mirroring());
  EXPECT_EQ(allocations_of_steps(model, {}), 0);
}

// Filters in the live path: the model's output chain (joint limits with a velocity bound,
// then a 1€ filter) and the session's input moving mean run inside every step. The responder
// of arm_mirroring has the 24 Kinect-style channels, so the limits are kinect_joint_map()'s
// with a velocity limit of 2 rad/s set on every channel.
TEST(RealTime, FilteredStepDoesNotAllocate) {
  duet::JointMap body = duet::kinect_joint_map();
  for (duet::Index c = 0; c < body.size(); ++c) {
    duet::ChannelLimit l = body.limit(c);
    l.max_velocity = 2.0;
    body.set_limit(c, l);
  }
  duet::InteractionModel model{duet::Pca{{.dimension = 6}},
                               duet::Windowed<duet::Linear>{{.window = 10}},
                               duet::KnnExpander{{.k = 8}}};
  model.learn(duet::arm_mirroring(),
              duet::ModelFilters{.output = duet::JointLimits{{.body = body, .frame_period = 0.05}} |
                                           duet::OneEuro{{.rate_hz = 20.0, .beta = 0.1}}});
  EXPECT_EQ(allocations_of_steps(model, {.input = duet::MovingMean{{.window = 8}}}), 0);
  EXPECT_EQ(allocations_of_steps(model, {.smoothing = 4, .input = duet::OneEuro{}}), 0);
}

}  // namespace
