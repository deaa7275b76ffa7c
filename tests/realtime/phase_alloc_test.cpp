// Session steps (masked and unmasked) and reset(start_pose) of PhaseMapper models allocate
// nothing: every global operator new is counted, and Eigen's no-malloc switch is set while
// the steps run (build with EIGEN_RUNTIME_NO_MALLOC, as the other real-time test).
//
// support/counting_new.hpp replaces operator new here, as in session_alloc_test.cpp: this
// file is its own executable, not a source added to that one.
#include <duet/data/arm_mirroring.hpp>
#include <duet/expand/knn_expander.hpp>
#include <duet/expand/linear_expander.hpp>
#include <duet/map/phase_mapper.hpp>
#include <duet/model/interaction_model.hpp>
#include <duet/model/session.hpp>
#include <duet/reduce/identity.hpp>
#include <duet/reduce/pca.hpp>

#include <support/counting_new.hpp>
#include <support/no_alloc_scope.hpp>

#include <gtest/gtest.h>

#include <atomic>
#include <cstdlib>
#include <limits>
#include <new>
#include <utility>

namespace {

using IdentityModel =
    duet::InteractionModel<duet::Identity, duet::PhaseMapper, duet::LinearExpander>;
using PcaModel = duet::InteractionModel<duet::Pca, duet::PhaseMapper, duet::KnnExpander>;

constexpr duet::Index steps = 600;  // the 240-frame take played back and forth 2.5 times

// noexcept is part of the live path's contract, checked statically on the member functions'
// types (a noexcept(...) call expression would also see Eigen::Ref's copy constructor, which
// is not declared noexcept): each cast picks one overload and only compiles if it is noexcept.
template <class S>
concept LivePathIsNoexcept = requires {
  static_cast<duet::StepResult (S::*)(duet::FrameIn, duet::FrameOut) noexcept>(&S::step);
  static_cast<bool (S::*)(duet::FrameIn) noexcept>(&S::reset);
  static_cast<void (S::*)() noexcept>(&S::reset);
};
static_assert(LivePathIsNoexcept<IdentityModel::SessionType>);
static_assert(LivePathIsNoexcept<PcaModel::SessionType>);
static_assert(requires {
  static_cast<duet::StepResult (IdentityModel::SessionType::*)(duet::FrameIn, duet::FrameIn,
                                                                duet::FrameOut) noexcept>(
      &IdentityModel::SessionType::step);
});

// Counts the allocations of `steps` session steps over the take played back and forth, with a
// NaN frame, a wrong-sized frame, reset(start_pose), a bad start pose and a plain reset now and
// then; `masked` also runs masked steps (a moving pattern of unobserved channels holding NaN).
template <class Model>
long allocations_of_steps(const Model& model, bool masked) {
  const duet::Demonstration demo = duet::arm_mirroring({.seed = 5});
  auto session = model.session({.smoothing = 4, .start_frames = 20.0});
  duet::Vector out(model.responder_dimension());
  duet::Vector nan_frame = demo.user.frames.col(0);
  nan_frame[2] = std::numeric_limits<double>::quiet_NaN();
  const duet::Vector short_frame = demo.user.frames.col(0).head(3);
  const duet::Vector pose = model.rest_pose().array() + 0.2;
  const duet::Vector short_pose = pose.head(5);
  duet::Vector frame(model.user_dimension()), mask(model.user_dimension());
  const duet::Index frames = demo.user.size();
  long ok = 0, expected = 0;
  support::NoAllocScope scope;
  for (duet::Index i = 0; i < steps; ++i) {
    const duet::Index cycle = i % (2 * frames);
    const duet::Index t = cycle < frames ? cycle : 2 * frames - 1 - cycle;
    if (i % 97 == 0) (void)session.step(nan_frame, out);
    if (i % 101 == 0) (void)session.step(short_frame, out);
    if (i % 150 == 0) {
      EXPECT_TRUE(session.reset(pose));
    }
    if (i % 211 == 0) {
      EXPECT_FALSE(session.reset(short_pose));
    }
    if (i % 307 == 0) session.reset();
    ok += session.step(demo.user.frames.col(t), out).ok() ? 1 : 0;
    ++expected;
    if constexpr (Model::takes_masks) {
      if (masked) {
        frame = demo.user.frames.col(t);
        mask.setOnes();
        for (duet::Index c = i % 5; c < mask.size(); c += 5) {
          mask[c] = 0.0;
          frame[c] = std::numeric_limits<double>::quiet_NaN();
        }
        ok += session.step(frame, mask, out).ok() ? 1 : 0;
        ++expected;
        if (i % 103 == 0) (void)session.step(frame, mask.head(3), out);  // WrongSize
      }
    }
  }
  const long made = scope.allocations();
  EXPECT_EQ(ok, expected);
  EXPECT_TRUE(out.allFinite());
  return made;
}

TEST(RealTimePhase, IdentityPhaseMapperStepsDoNotAllocate) {
  IdentityModel model{duet::Identity{}, duet::PhaseMapper{}, duet::LinearExpander{}};
  model.learn(duet::arm_mirroring());
  EXPECT_EQ(allocations_of_steps(model, false), 0);
  EXPECT_EQ(allocations_of_steps(model, true), 0);
}

TEST(RealTimePhase, PcaPhaseMapperKnnStepsDoNotAllocate) {
  PcaModel model{duet::Pca{{.dimension = 4}}, duet::PhaseMapper{}, duet::KnnExpander{{.k = 8}}};
  model.learn(duet::arm_mirroring());
  EXPECT_EQ(allocations_of_steps(model, false), 0);
}

// The nearest-neighbour blend (w = 0.3) searches the gated training frames into the State's
// scratch: masked and unmasked steps still allocate nothing, with the default 20 neighbours
// and with one.
TEST(RealTimePhase, NearestBlendStepsDoNotAllocate) {
  IdentityModel model{duet::Identity{}, duet::PhaseMapper{{.nearest_weight = 0.3}},
                      duet::LinearExpander{}};
  model.learn(duet::arm_mirroring());
  ASSERT_EQ(model.mapper().params().nearest_weight, 0.3);  // the blend is on
  EXPECT_EQ(allocations_of_steps(model, false), 0);
  EXPECT_EQ(allocations_of_steps(model, true), 0);
  IdentityModel one{duet::Identity{},
                    duet::PhaseMapper{{.nearest_weight = 0.3, .nearest_count = 1}},
                    duet::LinearExpander{}};
  one.learn(duet::arm_mirroring());
  EXPECT_EQ(allocations_of_steps(one, true), 0);
  PcaModel pca{duet::Pca{{.dimension = 4}}, duet::PhaseMapper{{.nearest_weight = 0.3}},
               duet::KnnExpander{{.k = 8}}};
  pca.learn(duet::arm_mirroring());
  EXPECT_EQ(allocations_of_steps(pca, false), 0);
}

// The exact filter (no beam) touches every state each step: still no allocation.
TEST(RealTimePhase, ExactFilterDoesNotAllocate) {
  IdentityModel model{duet::Identity{}, duet::PhaseMapper{{.beam = 0.0}}, duet::LinearExpander{}};
  model.learn(duet::arm_mirroring());
  EXPECT_EQ(allocations_of_steps(model, true), 0);
}

}  // namespace
