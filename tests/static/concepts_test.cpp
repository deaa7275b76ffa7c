// Compile-only: every concept accepts its archetype and rejects each near-miss.
#include <duet/duet.hpp>

#include <span>

namespace archetype {
using namespace duet;

struct Reducer {
  void fit(FramesIn) {}
  [[nodiscard]] const Matrix& embedding() const { return embedding_; }
  [[nodiscard]] Index dimension() const noexcept { return 0; }
  [[nodiscard]] Index input_dimension() const noexcept { return 0; }
  Matrix embedding_;
};
struct OutOfSample : Reducer {
  void project(FrameIn, FrameOut) const noexcept {}
};
struct Expander {
  struct State {};
  void fit(FramesIn, FramesIn) {}
  [[nodiscard]] State initial_state() const { return {}; }
  void reset(State&) const noexcept {}
  void expand(State&, FrameIn, FrameOut) const noexcept {}
  [[nodiscard]] Index input_dimension() const noexcept { return 0; }
  [[nodiscard]] Index output_dimension() const noexcept { return 0; }
};
struct Mapper {
  struct State {};
  void fit(std::span<const Matrix>, std::span<const Matrix>) {}
  [[nodiscard]] State initial_state() const { return {}; }
  void reset(State&) const noexcept {}
  void step(State&, FrameIn, FrameOut) const noexcept {}
  [[nodiscard]] Index input_dimension() const noexcept { return 0; }
  [[nodiscard]] Index output_dimension() const noexcept { return 0; }
};

// Reducer near-misses.
struct NoFit { const Matrix& embedding() const { return m; } Index dimension() const noexcept { return 0; } Index input_dimension() const noexcept { return 0; } Matrix m; };
struct EmbeddingByValue : Reducer { Matrix embedding() const { return {}; } };
struct ThrowingDimension : Reducer { Index dimension() const { return 0; } };
struct NoInputDimension { void fit(FramesIn) {} const Matrix& embedding() const { return m; } Index dimension() const noexcept { return 0; } Matrix m; };
struct MoveOnlyReducer : Reducer { MoveOnlyReducer() = default; MoveOnlyReducer(MoveOnlyReducer&&) = default; MoveOnlyReducer& operator=(MoveOnlyReducer&&) = default; };
struct ThrowingProject : Reducer { void project(FrameIn, FrameOut) const {} };
struct MutatingProject : Reducer { void project(FrameIn, FrameOut) noexcept {} };

// Expander near-misses.
struct ExpanderNoState { void fit(FramesIn, FramesIn) {} };
struct ThrowingExpand : Expander { void expand(State&, FrameIn, FrameOut) const {} };
struct ThrowingExpanderReset : Expander { void reset(State&) const {} };
struct ExpanderWrongFit : Expander { void fit(FramesIn) {} };
struct ExpanderNoDimensions { struct State {}; void fit(FramesIn, FramesIn) {} State initial_state() const { return {}; } void reset(State&) const noexcept {} void expand(State&, FrameIn, FrameOut) const noexcept {} };

// Mapper near-misses.
struct ThrowingStep : Mapper { void step(State&, FrameIn, FrameOut) const {} };
struct StatelessStep : Mapper { void step(FrameIn, FrameOut) const noexcept {} };
struct ThrowingMapperReset : Mapper { void reset(State&) const {} };
struct MapperSingleSequence : Mapper { void fit(FramesIn, FramesIn) {} };
struct MapperWrongInitialState : Mapper { int initial_state() const { return 0; } };
}  // namespace archetype

static_assert(duet::Reducer<archetype::Reducer>);
static_assert(!duet::OutOfSampleReducer<archetype::Reducer>);
static_assert(duet::OutOfSampleReducer<archetype::OutOfSample>);
static_assert(!duet::Reducer<archetype::NoFit>);
static_assert(!duet::Reducer<archetype::EmbeddingByValue>);
static_assert(!duet::Reducer<archetype::ThrowingDimension>);
static_assert(!duet::Reducer<archetype::NoInputDimension>);
static_assert(!duet::Reducer<archetype::MoveOnlyReducer>);
static_assert(!duet::OutOfSampleReducer<archetype::ThrowingProject>);
static_assert(!duet::OutOfSampleReducer<archetype::MutatingProject>);

static_assert(duet::Expander<archetype::Expander>);
static_assert(!duet::Expander<archetype::ExpanderNoState>);
static_assert(!duet::Expander<archetype::ThrowingExpand>);
static_assert(!duet::Expander<archetype::ThrowingExpanderReset>);
static_assert(!duet::Expander<archetype::ExpanderWrongFit>);
static_assert(!duet::Expander<archetype::ExpanderNoDimensions>);

static_assert(duet::Mapper<archetype::Mapper>);
static_assert(!duet::Mapper<archetype::ThrowingStep>);
static_assert(!duet::Mapper<archetype::StatelessStep>);
static_assert(!duet::Mapper<archetype::ThrowingMapperReset>);
static_assert(!duet::Mapper<archetype::MapperSingleSequence>);
static_assert(!duet::Mapper<archetype::MapperWrongInitialState>);

// The library's own models.
static_assert(duet::OutOfSampleReducer<duet::Pca>);
static_assert(duet::OutOfSampleReducer<duet::Identity>);
static_assert(duet::Expander<duet::KnnExpander>);
static_assert(duet::Expander<duet::LinearExpander>);
static_assert(!duet::Expander<duet::NeighborProjector>);  // a projector, not an expander
static_assert(duet::Mapper<duet::Linear>);
static_assert(duet::Mapper<duet::PhaseMapper>);
static_assert(duet::Mapper<duet::Windowed<duet::PhaseMapper>>);
static_assert(duet::Mapper<duet::Windowed<duet::Linear>>);
static_assert(duet::Mapper<duet::Mlp>);
static_assert(duet::Mapper<duet::Windowed<duet::Mlp>>);
static_assert(duet::Mapper<duet::Esn>);
static_assert(duet::Mapper<duet::Windowed<duet::Esn>>);
static_assert(duet::Mapper<duet::Windowed<duet::Windowed<duet::Linear>>>);
static_assert(!duet::Mapper<duet::Pca>);

// Defaults are valid: every component is default-constructible.
static_assert(std::default_initializable<duet::Pca>);
static_assert(std::default_initializable<duet::KnnExpander>);
static_assert(std::default_initializable<duet::Windowed<duet::Linear>>);

// Deduction: one reducer for both people.
using Model = decltype(duet::InteractionModel{duet::Pca{}, duet::Windowed<duet::Linear>{},
                                              duet::KnnExpander{}});
static_assert(std::same_as<Model, duet::InteractionModel<duet::Pca, duet::Windowed<duet::Linear>,
                                                         duet::KnnExpander, duet::Pca>>);
// The model only accepts models of the concepts.
template <class R, class M, class E>
concept Composable = requires { typename duet::InteractionModel<R, M, E>; };
static_assert(Composable<duet::Pca, duet::Linear, duet::KnnExpander>);
static_assert(!Composable<duet::Pca, duet::KnnExpander, duet::Linear>);

// ---- Filters ----------------------------------------------------------------------------
namespace archetype {
using namespace duet;
struct Frame : Pipeable {
  void prepare(Index) {}
  void reset() noexcept {}
  void apply(FrameOut) noexcept {}
};
struct Trajectory : Pipeable {
  [[nodiscard]] Recording apply(const Recording& r) const { return r; }
};
struct Posture : Pipeable {
  [[nodiscard]] Matrix apply(const Matrix& p) const { return p; }
};
// Frame filter near-misses.
struct ThrowingApply : Frame { void apply(FrameOut) {} };
struct ThrowingFilterReset : Frame { void reset() {} };
struct NoPrepare { void reset() noexcept {} void apply(FrameOut) noexcept {} };
struct MoveOnlyFrame : Frame { MoveOnlyFrame() = default; MoveOnlyFrame(MoveOnlyFrame&&) = default; MoveOnlyFrame& operator=(MoveOnlyFrame&&) = default; };
// Trajectory and posture near-misses.
struct MutatingTrajectory { Recording apply(const Recording& r) { return r; } };
struct TrajectoryToMatrix { Matrix apply(const Recording& r) const { return r.frames; } };
struct PostureInPlace { void apply(Matrix&) const {} };
}  // namespace archetype

static_assert(duet::FrameFilter<archetype::Frame>);
static_assert(!duet::FrameFilter<archetype::ThrowingApply>);
static_assert(!duet::FrameFilter<archetype::ThrowingFilterReset>);
static_assert(!duet::FrameFilter<archetype::NoPrepare>);
static_assert(!duet::FrameFilter<archetype::MoveOnlyFrame>);
static_assert(duet::TrajectoryFilter<archetype::Trajectory>);
static_assert(!duet::TrajectoryFilter<archetype::MutatingTrajectory>);
static_assert(!duet::TrajectoryFilter<archetype::TrajectoryToMatrix>);
static_assert(duet::PostureFilter<archetype::Posture>);
static_assert(!duet::PostureFilter<archetype::PostureInPlace>);
static_assert(!duet::FrameFilter<archetype::Trajectory> && !duet::PostureFilter<archetype::Trajectory>);

// The library's filters, each in its kind, and their chains and holders.
static_assert(duet::FrameFilter<duet::JointLimits>);
static_assert(duet::FrameFilter<duet::MovingMean>);
static_assert(duet::FrameFilter<duet::OneEuro>);
static_assert(duet::FrameFilter<duet::AnyFrameFilter>);
static_assert(duet::FrameFilter<duet::FilterChain<duet::MovingMean, duet::JointLimits>>);
static_assert(duet::TrajectoryFilter<duet::Denoise>);
static_assert(duet::TrajectoryFilter<duet::Arcs>);
static_assert(duet::TrajectoryFilter<duet::Anticipation>);
static_assert(duet::TrajectoryFilter<duet::SecondaryAction>);
static_assert(duet::TrajectoryFilter<duet::Happiness>);
static_assert(duet::TrajectoryFilter<duet::Sadness>);
static_assert(duet::TrajectoryFilter<duet::Anger>);
static_assert(duet::TrajectoryFilter<duet::AnyTrajectoryFilter>);
static_assert(duet::TrajectoryFilter<duet::TrajectoryChain<duet::Sadness, duet::Arcs>>);
static_assert(duet::PostureFilter<duet::Exaggeration>);
static_assert(duet::PostureFilter<duet::AnyPostureFilter>);
static_assert(!duet::TrajectoryFilter<duet::JointLimits> && !duet::FrameFilter<duet::Sadness>);
// | composes filters of one kind into the chain of that kind.
static_assert(std::same_as<decltype(duet::OneEuro{} | duet::JointLimits{}),
                           duet::FilterChain<duet::OneEuro, duet::JointLimits>>);
static_assert(std::same_as<decltype(duet::Sadness{} | duet::Arcs{} | duet::Denoise{}),
                           duet::TrajectoryChain<duet::Sadness, duet::Arcs, duet::Denoise>>);
static_assert(std::same_as<decltype(duet::Exaggeration{} | duet::Exaggeration{}),
                           duet::PostureChain<duet::Exaggeration, duet::Exaggeration>>);
template <class A, class B>
concept Pipes = requires(A a, B b) { a | b; };
static_assert(!Pipes<duet::OneEuro, duet::Sadness>);
static_assert(!Pipes<duet::Sadness, duet::Exaggeration>);
static_assert(!Pipes<duet::Matrix, duet::Matrix>);  // never for Eigen types
// Defaults are valid.
static_assert(std::default_initializable<duet::JointLimits> &&
              std::default_initializable<duet::Sadness> &&
              std::default_initializable<duet::Exaggeration> &&
              std::default_initializable<duet::SecondaryAction>);

// What a model file can hold (duet::Serializable): every reducer, mapper, expander, filter
// (frame, trajectory, posture), chain and holder of the library and the models composed of
// them; not an archetype without a serialize member.
static_assert(duet::Serializable<duet::Identity> && duet::Serializable<duet::Template> &&
              duet::Serializable<duet::PhaseMapper> &&
              duet::Serializable<duet::InteractionModel<duet::Identity, duet::PhaseMapper,
                                                        duet::LinearExpander>>);
static_assert(duet::Serializable<duet::Pca> && duet::Serializable<duet::Lle> &&
              duet::Serializable<duet::Isomap> && duet::Serializable<duet::ManifoldSculpting>);
static_assert(duet::Serializable<duet::Linear> && duet::Serializable<duet::Mlp> &&
              duet::Serializable<duet::Esn> && duet::Serializable<duet::Windowed<duet::Esn>>);
static_assert(duet::Serializable<duet::KnnExpander> && duet::Serializable<duet::LinearExpander> &&
              duet::Serializable<duet::NeighborProjector>);
static_assert(duet::Serializable<duet::JointLimits> && duet::Serializable<duet::MovingMean> &&
              duet::Serializable<duet::OneEuro> && duet::Serializable<duet::AnyFrameFilter> &&
              duet::Serializable<duet::FilterChain<duet::OneEuro, duet::JointLimits>>);
static_assert(duet::Serializable<Model>);
static_assert(duet::Serializable<duet::InteractionModel<duet::Isomap, duet::Windowed<duet::Mlp>,
                                                        duet::LinearExpander, duet::Lle>>);
static_assert(!duet::Serializable<archetype::Reducer> && !duet::Serializable<archetype::Mapper>);
static_assert(duet::Serializable<duet::Denoise> && duet::Serializable<duet::Arcs> &&
              duet::Serializable<duet::Anticipation> && duet::Serializable<duet::SecondaryAction>);
static_assert(duet::Serializable<duet::Sadness> && duet::Serializable<duet::Happiness> &&
              duet::Serializable<duet::Anger> && duet::Serializable<duet::Exaggeration>);
static_assert(duet::Serializable<duet::TrajectoryChain<duet::Sadness, duet::Arcs>> &&
              duet::Serializable<duet::PostureChain<duet::Exaggeration, duet::Exaggeration>>);
static_assert(duet::Serializable<duet::AnyTrajectoryFilter> &&
              duet::Serializable<duet::AnyPostureFilter>);
