// The thesis's three mappers side by side (chapter 7), on its synthetic scenarios and on
// real two-person recordings of people the model has never seen.
//
// Part 1, the thesis's tables 7.1–7.3: arm mirroring, yoga and defense, each learned from one
// synthetic take (seed 1) and replayed on another (seed 2), with Linear, Windowed<Mlp>
// (w = 10) and Esn between PCA posture spaces (d = 3) and a kd-tree expander; per mapper the
// min, max, mean, variance and standard deviation of the posture-space error, next to the
// thesis's own mean.
//
// Part 2, the HHI recordings (../shared/data/hhi, or --data): per interaction, leave one pair
// out — learn from every other pair's recordings, answer the held-out pair's — in both
// directions (user_1 → user_2 and user_2 → user_1), every person in their own per-frame body
// frame, PCA d = 6 for each person. Reported: the responder's mean per-joint Euclidean error
// in mm from frame 9 on, for each mapper and three references: the training mean pose, the
// responder's pose at the nearest training user pose, and the oracle floor (the responder's
// true posture-space point pushed through the expander, the kd-tree one and PCA's inverse).
// The mappers use their defaults with the kd-tree expander; the last column is a windowed
// Linear whose ridge is chosen by grouped cross-validation, through PCA's inverse. The truncated recording
// shaking/pair_0_rec_1 is trimmed to its 44 complete frames, as its README says.
//
// Part 3, phase-aware interaction on the same folds: duet::PhaseMapper (a template HMM over the
// user's body-frame joints, duet::Identity, expanded by duet::LinearExpander) beside the mean
// pose, the nearest pose, the mean of the 10 nearest (duet::NearestPoseResponse with k = 1
// and k = 10), the offline DTW of the held-out user to the template and the
// perfect-phase floor (the responder's own DTW to the template's responder). PhaseMapper runs
// with the library's defaults, and with choices made by an inner leave-one-pair-out loop that
// never sees the held-out pair (every other pair of every interaction and direction held out
// in turn, learned from the remaining pairs): its setting from a 22-point grid (variance
// floor × emission scale × template resolution), the prior of its user-offset estimate, the
// weight of its nearest-neighbour blend, and τ for the responder's start pose given to
// Session::reset (both duet::StartBlend rules). Then, with the defaults: the held-out pair
// replayed at 0.3×, 0.5×, 2× and 2.5× speed (user and responder retimed alike by
// duet::retime, ratio to the recorded speed); the right elbow and hand masked
// for a random 30% of frames (ratio to unmasked); and whether the phase estimate stays
// monotone within its spread and reaches the end.
//
//   compare_mappers [--data ../shared/data] [--synthetic-only] [--phase-only] [--threads 2]
#include <duet/duet.hpp>

#include <CLI/CLI.hpp>

#include <algorithm>
#include <array>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <functional>
#include <limits>
#include <iostream>
#include <map>
#include <utility>
#include <string>
#include <vector>

namespace {

using duet::Index;
using duet::Matrix;

constexpr Index scored_from = 9;  // the first frame scored on HHI, once a window of 10 is full

// ---- Part 1: the synthetic scenarios ------------------------------------------------------

// The thesis fitted each mapper to its one recording and scored the mapping of that same
// recording; so does the first block of columns. The last column scores another take (seed 2)
// of the same scenario, which the model has never seen. "as in the thesis" rows fit the take:
// the Mlp has 32 tanh units and no held-out tail, the Esn fixed settings; "defaults" rows use
// the automatic layer size with early stopping and the automatic ESN search, which aim at
// unseen takes.
struct Row {
  const char* mapper;
  double thesis;  // the thesis's mean error for this scenario and mapper, or NaN
  duet::ErrorStatistics learned;
  double unseen = 0.0;
};

template <class Mapper>
Row synthetic_row(const char* name, double thesis, const duet::Demonstration& train,
                  const duet::Demonstration& test, Mapper mapper) {
  duet::InteractionModel model{duet::Pca{{.dimension = 3}}, std::move(mapper),
                               duet::KnnExpander{}};
  model.learn(train);
  return {name, thesis, model.evaluate(train).posture, model.evaluate(test).posture.mean};
}

void synthetic_table(const char* title, const std::function<duet::Demonstration(std::uint64_t)>& take,
                     std::array<double, 3> thesis) {
  const duet::Demonstration train = take(1), test = take(2);
  constexpr double none = std::numeric_limits<double>::quiet_NaN();
  const duet::Mlp::Params fit_the_take{.hidden = {32}, .max_epochs = 2000,
                                       .validation_fraction = 0.0};
  const std::array<Row, 5> rows = {
      synthetic_row("Linear", thesis[0], train, test, duet::Linear{}),
      synthetic_row("Windowed<Mlp>", thesis[1], train, test,
                    duet::Windowed<duet::Mlp>{{.window = 10}, duet::Mlp{fit_the_take}}),
      synthetic_row("Esn", thesis[2], train, test, duet::Esn{{.search = {.candidates = 0}}}),
      synthetic_row("Windowed<Mlp> defaults", none, train, test,
                    duet::Windowed<duet::Mlp>{{.window = 10}}),
      synthetic_row("Esn defaults", none, train, test, duet::Esn{})};
  std::printf("\n%s: posture-space error on the learned take (seed 1), and on an unseen take\n",
              title);
  std::printf("%-23s %8s %8s %8s %8s %8s %8s %8s\n", "mapper", "min", "max", "mean",
              "variance", "std dev", "thesis", "unseen");
  for (const Row& r : rows)
    std::printf("%-23s %8.4f %8.4f %8.4f %8.4f %8.4f %8.4f %8.4f\n", r.mapper, r.learned.min,
                r.learned.max, r.learned.mean, r.learned.variance,
                r.learned.standard_deviation, r.thesis, r.unseen);
}

// ---- Part 2: HHI, leave one pair out ------------------------------------------------------

// Every fold of the protocol (interaction × held-out pair × direction), as a fold record F
// with `interaction`, `held_out_pair` and `direction`, then `run(fold, catalogue)` on each, the
// folds in parallel.
template <class F, class Run>
std::vector<F> run_folds(const std::vector<duet::HhiRecording>& catalogue, Index threads,
                         Run run) {
  std::vector<F> folds;
  for (const char* interaction : {"waving", "shaking", "rocket", "parachute"}) {
    std::vector<int> pairs;
    for (const duet::HhiRecording& r : catalogue)
      if (r.interaction == interaction &&
          std::find(pairs.begin(), pairs.end(), r.pair) == pairs.end())
        pairs.push_back(r.pair);
    for (int pair : pairs)
      for (duet::HhiDirection direction :
           {duet::HhiDirection::User1ToUser2, duet::HhiDirection::User2ToUser1}) {
        F fold{};
        fold.interaction = interaction;
        fold.held_out_pair = pair;
        fold.direction = direction;
        folds.push_back(std::move(fold));
      }
  }
  const Index workers = duet::detail::worker_count(threads, static_cast<Index>(folds.size()));
  duet::detail::parallel_for(static_cast<Index>(folds.size()), workers,
                             [&](Index begin, Index end, Index) {
                               for (Index i = begin; i < end; ++i)
                                 run(folds[static_cast<std::size_t>(i)], catalogue);
                             });
  return folds;
}

enum Column {
  MeanPose,
  Nearest,
  Oracle,
  LinearOracle,
  LinearMapper,
  MlpMapper,
  EsnMapper,
  RidgeLinear,
  Columns
};
constexpr std::array<const char*, Columns> column_names = {
    "mean pose", "nearest", "oracle", "oracle (lin.)", "Linear", "Mlp", "Esn", "ridge CV (lin.)"};

struct Fold {
  std::string interaction;
  int held_out_pair = 0;
  duet::HhiDirection direction{};
  std::array<double, Columns> error{};  // mean over the held-out recordings, mm
};

template <class Mapper, class Expander = duet::KnnExpander>
double hhi_error(const std::vector<duet::Demonstration>& train,
                 const std::vector<duet::Demonstration>& test, Mapper mapper,
                 double* oracle = nullptr, Expander expander = {}) {
  duet::InteractionModel model{duet::Pca{{.dimension = 6}}, std::move(mapper),
                               std::move(expander)};
  model.learn(train);
  double error = 0.0, floor = 0.0;
  for (const duet::Demonstration& d : test) {
    const duet::Evaluation e = model.evaluate(d);
    error += duet::mean_joint_distance(e.predicted.frames, d.responder.frames, scored_from);
    floor += duet::mean_joint_distance(duet::oracle_response(model, e), d.responder.frames,
                                       scored_from);
  }
  if (oracle != nullptr) *oracle = floor / static_cast<double>(test.size());
  return error / static_cast<double>(test.size());
}

void run_fold(Fold& fold, const std::vector<duet::HhiRecording>& catalogue) {
  std::vector<duet::Demonstration> train, test;
  for (const duet::HhiRecording& r : catalogue) {
    if (r.interaction != fold.interaction) continue;
    const duet::Demonstration d = duet::to_body_frame(
        duet::read_hhi(r, fold.direction, {.truncated = duet::HhiTruncated::Drop}));
    (r.pair == fold.held_out_pair ? test : train).push_back(d);
  }
  const duet::Vector mean = duet::mean_responder_pose(train);
  duet::NearestPoseResponse nearest;
  nearest.fit(train);
  for (const duet::Demonstration& d : test) {
    const Matrix constant = mean.replicate(1, d.responder.size());
    fold.error[MeanPose] += duet::mean_joint_distance(constant, d.responder.frames, scored_from);
    fold.error[Nearest] +=
        duet::mean_joint_distance(nearest.respond(d.user.frames), d.responder.frames, scored_from);
  }
  fold.error[MeanPose] /= static_cast<double>(test.size());
  fold.error[Nearest] /= static_cast<double>(test.size());
  fold.error[LinearMapper] = hhi_error(train, test, duet::Linear{}, &fold.error[Oracle]);
  fold.error[MlpMapper] = hhi_error(train, test, duet::Windowed<duet::Mlp>{{.window = 10}});
  fold.error[EsnMapper] = hhi_error(train, test, duet::Esn{});
  // Ridge by grouped cross-validation (each training recording held out in turn) over a
  // window of 10, expanded by PCA's inverse: the numpy reference's best mapper.
  std::vector<double> grid;
  for (double r = 1e-4; r <= 1e4; r *= 10.0) grid.push_back(r);
  fold.error[RidgeLinear] =
      hhi_error(train, test,
                duet::Windowed<duet::Linear>{{.window = 10}, duet::Linear{{.ridge_grid = grid}}},
                &fold.error[LinearOracle], duet::LinearExpander{});
}

// ---- Part 3: phase-aware interaction ---------------------------------------------------

using PhaseModel = duet::InteractionModel<duet::Identity, duet::PhaseMapper, duet::LinearExpander>;

constexpr std::array<const char*, 4> interactions = {"waving", "shaking", "rocket", "parachute"};
constexpr std::array<duet::HhiDirection, 2> directions = {duet::HhiDirection::User1ToUser2,
                                                          duet::HhiDirection::User2ToUser1};

struct PhaseSetting {
  double variance_floor, emission_scale;
  double resolution;  // template frames per medoid frame; max_skip is 4 × resolution
};
constexpr std::array<PhaseSetting, 22> phase_grid = {
    {{1.0, 0.03, 0.5}, {1.0, 0.05, 0.5}, {1.0, 0.1, 0.5},  {1.0, 0.3, 0.5},  {3.0, 0.03, 0.5},
     {3.0, 0.05, 0.5}, {3.0, 0.1, 0.5},  {3.0, 0.3, 0.5},  {10.0, 0.1, 0.5}, {10.0, 0.3, 0.5},
     {10.0, 1.0, 0.5}, {1.0, 0.03, 1.0}, {1.0, 0.05, 1.0}, {1.0, 0.1, 1.0},  {1.0, 0.3, 1.0},
     {3.0, 0.03, 1.0}, {3.0, 0.05, 1.0}, {3.0, 0.1, 1.0},  {3.0, 0.3, 1.0},  {10.0, 0.1, 1.0},
     {10.0, 0.3, 1.0}, {10.0, 1.0, 1.0}}};
constexpr std::array<double, 4> nearest_weights = {0.0, 0.15, 0.3, 0.5};
constexpr std::array<double, 4> start_taus = {10.0, 30.0, 100.0, 300.0};
constexpr std::array<double, 6> offset_priors = {std::numeric_limits<double>::infinity(), 10.0,
                                                 30.0, 100.0, 300.0, 1000.0};
constexpr std::array<double, 4> speeds = {0.3, 0.5, 2.0, 2.5};

// Every recording of one interaction in one direction, in the body frame, with its pair.
struct Paired {
  int pair = 0;
  duet::Demonstration demo;
};
using PhaseData = std::array<std::array<std::vector<Paired>, directions.size()>, interactions.size()>;

PhaseData read_phase_data(const std::vector<duet::HhiRecording>& catalogue) {
  PhaseData data;
  for (std::size_t i = 0; i < interactions.size(); ++i)
    for (std::size_t d = 0; d < directions.size(); ++d)
      for (const duet::HhiRecording& r : catalogue)
        if (r.interaction == interactions[i])
          data[i][d].push_back({r.pair, duet::to_body_frame(duet::read_hhi(
                                            r, directions[d],
                                            {.truncated = duet::HhiTruncated::Drop}))});
  return data;
}

// The demonstrations of `all` whose pair is (or, with `keep` false, is not) one of `pairs`.
std::vector<duet::Demonstration> select(const std::vector<Paired>& all,
                                        std::initializer_list<int> pairs, bool keep) {
  std::vector<duet::Demonstration> out;
  for (const Paired& p : all)
    if ((std::find(pairs.begin(), pairs.end(), p.pair) != pairs.end()) == keep)
      out.push_back(p.demo);
  return out;
}

PhaseModel learn_phase(const std::vector<duet::Demonstration>& train,
                       const duet::PhaseMapper::Params& params) {
  PhaseModel model{duet::Identity{}, duet::PhaseMapper{params}, duet::LinearExpander{}};
  model.learn(train);
  return model;
}

duet::PhaseMapper::Params with(PhaseSetting setting) {
  return {.templates = {.resolution = setting.resolution},
          .max_skip = std::lround(4.0 * setting.resolution),
          .variance_floor = setting.variance_floor,
          .emission_scale = setting.emission_scale};
}

// The library's defaults with the given nearest-neighbour blend weight.
duet::PhaseMapper::Params blended(double nearest_weight) {
  return {.nearest_weight = nearest_weight};
}

// The library's defaults with the given user-offset prior.
duet::PhaseMapper::Params adapting(double user_offset_prior) {
  return {.user_offset_prior = user_offset_prior};
}

// One live replay: the outputs, and the phase estimate frame by frame.
struct Replay {
  Matrix frames;
  std::vector<double> phase, spread;
};

Replay replay(const PhaseModel& model, const duet::Demonstration& d,
              const duet::SessionParams& params = {}, bool start_pose = false,
              const Matrix* observed = nullptr) {
  duet::Session<PhaseModel> session(model, params);
  if (start_pose) session.reset(d.responder.frames.col(0));
  Replay r{Matrix(model.responder_dimension(), d.user.size()), {}, {}};
  duet::Vector out(model.responder_dimension());
  for (Index t = 0; t < d.user.size(); ++t) {
    const duet::StepResult step = observed != nullptr
                                      ? session.step(d.user.frames.col(t), observed->col(t), out)
                                      : session.step(d.user.frames.col(t), out);
    r.frames.col(t) = out;
    r.phase.push_back(step.phase);
    r.spread.push_back(step.phase_spread);
  }
  return r;
}

double score(const Matrix& predicted, const duet::Demonstration& d) {
  return duet::mean_joint_distance(predicted, d.responder.frames, scored_from);
}

// What the inner folds chose for one held-out pair.
struct Choice {
  PhaseSetting setting{};  // the grid's best
  double beta = 0.0;  // the nearest-neighbour blend's weight, with the defaults
  double tau = 0.0;   // the start pose's time constant, frames, with the defaults
  double user_offset_prior = 0.0;  // the user offset's prior, frames, with the defaults
};

// The inner folds for held-out pair `held`: in every interaction and both directions, each
// other pair held out in turn and answered by a model learned from the remaining pairs (never
// `held`, whose people are the test's everywhere). Each choice minimises the error summed over
// all these inner folds (one interaction's 3 or 4 alone choose noisily): the grid's setting,
// and, for the library's defaults, the user-offset prior, the blend weight and the start
// pose's τ.
Choice choose_by_inner_folds(const PhaseData& data, int held) {
  struct Inner {
    std::vector<duet::Demonstration> train, test;
  };
  std::vector<Inner> inner;
  for (std::size_t i = 0; i < interactions.size(); ++i)
    for (std::size_t d = 0; d < directions.size(); ++d) {
      std::vector<int> pairs;
      for (const Paired& p : data[i][d])
        if (p.pair != held && std::find(pairs.begin(), pairs.end(), p.pair) == pairs.end())
          pairs.push_back(p.pair);
      for (int q : pairs)
        inner.push_back({select(data[i][d], {held, q}, false), select(data[i][d], {q}, true)});
    }
  std::array<double, phase_grid.size()> error{};
  std::array<double, nearest_weights.size()> blend{};
  std::array<double, start_taus.size()> start{};
  std::array<double, offset_priors.size()> offset{};
  for (const Inner& f : inner) {
    for (std::size_t o = 0; o < offset_priors.size(); ++o) {
      const PhaseModel model = learn_phase(f.train, adapting(offset_priors[o]));
      for (const duet::Demonstration& t : f.test) offset[o] += score(replay(model, t).frames, t);
    }
    for (std::size_t g = 0; g < phase_grid.size(); ++g) {
      const PhaseModel model = learn_phase(f.train, with(phase_grid[g]));
      for (const duet::Demonstration& t : f.test) error[g] += score(replay(model, t).frames, t);
    }
    for (std::size_t b = 0; b < nearest_weights.size(); ++b) {
      const PhaseModel model = learn_phase(f.train, blended(nearest_weights[b]));
      for (const duet::Demonstration& t : f.test) {
        blend[b] += score(replay(model, t).frames, t);
        if (b == 0)
          for (std::size_t k = 0; k < start_taus.size(); ++k)
            start[k] += score(replay(model, t, {.start_frames = start_taus[k]}, true).frames, t);
      }
    }
  }
  const auto best = [](const auto& e) {
    return static_cast<std::size_t>(std::min_element(e.begin(), e.end()) - e.begin());
  };
  Choice choice;
  choice.setting = phase_grid[best(error)];
  choice.beta = nearest_weights[best(blend)];
  choice.tau = start_taus[best(start)];
  choice.user_offset_prior = offset_priors[best(offset)];
  return choice;
}

enum PhaseColumn {
  PMeanPose,
  PNearest,
  PNearest10,
  PDtw,
  PHmm,
  PHmmInner,
  PHmmOffset,
  PHmmNearest,
  PStartOffset,
  PStartFade,
  PFloor,
  PhaseColumns
};
constexpr std::array<const char*, PhaseColumns> phase_names = {
    "mean pose",      "nearest",          "10 nearest",  "DTW (offline)",
    "template HMM",   "HMM inner grid",   "HMM inner offset", "HMM+nearest",
    "+start offset",  "+start fade",      "phase floor"};

struct PhaseFold {
  std::string interaction;
  int held_out_pair = 0;
  duet::HhiDirection direction{};
  std::array<double, PhaseColumns> error{};
  std::array<double, speeds.size()> speed_ratio{};
  double masked_ratio = 0.0;
  Choice choice{};
  int recordings = 0, monotone = 0, reaches_end = 0;
};

void run_phase_fold(PhaseFold& fold, const PhaseData& data, const Choice& choice) {
  const auto i = static_cast<std::size_t>(
      std::find(interactions.begin(), interactions.end(), fold.interaction) -
      interactions.begin());
  const auto d = static_cast<std::size_t>(
      std::find(directions.begin(), directions.end(), fold.direction) - directions.begin());
  const std::vector<duet::Demonstration> train =
      select(data[i][d], {fold.held_out_pair}, false);
  const std::vector<duet::Demonstration> test = select(data[i][d], {fold.held_out_pair}, true);
  fold.choice = choice;
  const PhaseModel model = learn_phase(train, {});
  const PhaseModel tuned = learn_phase(train, with(choice.setting));
  const PhaseModel mixed = learn_phase(train, blended(choice.beta));
  const PhaseModel adapted = learn_phase(train, adapting(choice.user_offset_prior));
  const duet::Template& tmpl = model.mapper().learned_template();
  const duet::Vector mean = duet::mean_responder_pose(train);
  duet::NearestPoseResponse nearest, nearest10{{.k = 10}};
  nearest.fit(train);
  nearest10.fit(train);
  const duet::SessionParams offset{.start_frames = choice.tau};
  const duet::SessionParams fade{.start_blend = duet::StartBlend::Fade,
                                 .start_frames = choice.tau};
  duet::Rng rng(static_cast<std::uint64_t>(1000 + fold.held_out_pair));
  std::array<double, speeds.size()> speed_error{};
  double masked = 0.0;
  for (const duet::Demonstration& t : test) {
    const Index n = t.user.size();
    fold.error[PMeanPose] += score(mean.replicate(1, n), t);
    fold.error[PNearest] += score(nearest.respond(t.user.frames), t);
    fold.error[PNearest10] += score(nearest10.respond(t.user.frames), t);
    Matrix aligned(t.responder.dimension(), n);
    for (const auto& [s, f] : duet::dtw(tmpl.user_mean(), t.user.frames).path)
      aligned.col(f) = tmpl.responder_mean().col(s);
    fold.error[PDtw] += score(aligned, t);
    for (const auto& [s, f] : duet::dtw(tmpl.responder_mean(), t.responder.frames).path)
      aligned.col(f) = tmpl.responder_mean().col(s);
    fold.error[PFloor] += score(aligned, t);
    const Replay hmm = replay(model, t);
    fold.error[PHmm] += score(hmm.frames, t);
    fold.error[PHmmInner] += score(replay(tuned, t).frames, t);
    fold.error[PHmmOffset] += score(replay(adapted, t).frames, t);
    fold.error[PHmmNearest] += score(replay(mixed, t).frames, t);
    fold.error[PStartOffset] += score(replay(model, t, offset, true).frames, t);
    fold.error[PStartFade] += score(replay(model, t, fade, true).frames, t);
    // Monotone within the spread: no step back by more than both frames' spreads together.
    bool monotone = true;
    for (std::size_t f = 1; f < hmm.phase.size(); ++f)
      monotone = monotone && hmm.phase[f] >= hmm.phase[f - 1] - hmm.spread[f] - hmm.spread[f - 1];
    ++fold.recordings;
    fold.monotone += monotone ? 1 : 0;
    fold.reaches_end += hmm.phase.back() + hmm.spread.back() >= 0.95 ? 1 : 0;
    for (std::size_t k = 0; k < speeds.size(); ++k) {
      const duet::Demonstration fast{duet::retime(t.user, speeds[k]),
                                     duet::retime(t.responder, speeds[k])};
      speed_error[k] += score(replay(model, fast).frames, fast);
    }
    Matrix observed = Matrix::Ones(t.user.dimension(), n);
    for (Index f = 0; f < n; ++f)
      if (duet::uniform01(rng) < 0.3)
        for (Index joint : {4, 6}) observed.block(3 * joint, f, 3, 1).setZero();
    masked += score(replay(model, t, {}, false, &observed).frames, t);
  }
  for (double& e : fold.error) e /= static_cast<double>(test.size());
  for (std::size_t k = 0; k < speeds.size(); ++k)
    fold.speed_ratio[k] = speed_error[k] / static_cast<double>(test.size()) / fold.error[PHmm];
  fold.masked_ratio = masked / static_cast<double>(test.size()) / fold.error[PHmm];
}

std::string describe(const PhaseSetting& s) {
  char text[96];
  std::snprintf(text, sizeof text, "floor %g scale %g resolution %g", s.variance_floor,
                s.emission_scale, s.resolution);
  return text;
}

void phase_tables(const std::filesystem::path& folder, Index threads) {
  const std::vector<duet::HhiRecording> catalogue = duet::hhi_catalogue(folder);
  const PhaseData data = read_phase_data(catalogue);
  // The inner folds depend only on the held-out pair: choose once for each.
  std::vector<int> pairs;
  for (const duet::HhiRecording& r : catalogue)
    if (std::find(pairs.begin(), pairs.end(), r.pair) == pairs.end()) pairs.push_back(r.pair);
  std::sort(pairs.begin(), pairs.end());
  std::vector<Choice> choices(pairs.size());
  duet::detail::parallel_for(
      static_cast<Index>(choices.size()),
      duet::detail::worker_count(threads, static_cast<Index>(choices.size())),
      [&](Index begin, Index end, Index) {
        for (Index c = begin; c < end; ++c) {
          choices[static_cast<std::size_t>(c)] =
              choose_by_inner_folds(data, pairs[static_cast<std::size_t>(c)]);
        }
      });
  const auto choice_for = [&](const PhaseFold& f) -> const Choice& {
    return choices[static_cast<std::size_t>(
        std::find(pairs.begin(), pairs.end(), f.held_out_pair) - pairs.begin())];
  };
  const std::vector<PhaseFold> folds = run_folds<PhaseFold>(
      catalogue, threads, [&](PhaseFold& f, const std::vector<duet::HhiRecording>&) {
        run_phase_fold(f, data, choice_for(f));
      });
  std::printf("\nHHI, phase-aware (PhaseMapper on body-frame joints), same folds: responder's "
              "mean per-joint error in mm (ratio to the mean pose)\n");
  std::printf("%-10s %5s", "", "folds");
  for (const char* name : phase_names) std::printf(" %15s", name);
  std::printf("\n");
  std::array<int, PhaseColumns> better{};
  auto row = [&](const std::string& label, const std::function<bool(const PhaseFold&)>& in) {
    std::array<double, PhaseColumns> sum{};
    int count = 0;
    for (const PhaseFold& f : folds) {
      if (!in(f)) continue;
      ++count;
      for (std::size_t c = 0; c < PhaseColumns; ++c) {
        sum[c] += f.error[c];
        if (label == "overall" && f.error[c] < f.error[PMeanPose]) ++better[c];
      }
    }
    std::printf("%-10s %5d", label.c_str(), count);
    for (std::size_t c = 0; c < PhaseColumns; ++c)
      std::printf(" %6.1f (%5.3f×)", sum[c] / count, sum[c] / sum[PMeanPose]);
    std::printf("\n");
  };
  for (const char* interaction : interactions)
    row(interaction, [&](const PhaseFold& f) { return f.interaction == interaction; });
  row("overall", [](const PhaseFold&) { return true; });
  std::printf("%-10s %5s", "beats mean", "");
  for (std::size_t c = 0; c < PhaseColumns; ++c)
    std::printf(" %8d of %3zu", better[c], folds.size());
  std::printf("\n\nrobustness of the template HMM (its error ÷ its error on the recorded, "
              "unmasked user; mean over folds, worst fold)\n");
  for (std::size_t k = 0; k <= speeds.size(); ++k) {
    double sum = 0.0, worst = 0.0;
    for (const PhaseFold& f : folds) {
      const double r = k < speeds.size() ? f.speed_ratio[k] : f.masked_ratio;
      sum += r;
      worst = std::max(worst, r);
    }
    if (k < speeds.size())
      std::printf("  speed %.1f×                                %6.3f  (worst %.3f)\n",
                  speeds[k], sum / static_cast<double>(folds.size()), worst);
    else
      std::printf("  right elbow+hand masked in 30%% of frames  %6.3f  (worst %.3f)\n",
                  sum / static_cast<double>(folds.size()), worst);
  }
  int recordings = 0, monotone = 0, reaches = 0;
  for (const PhaseFold& f : folds) {
    recordings += f.recordings;
    monotone += f.monotone;
    reaches += f.reaches_end;
  }
  std::printf("phase estimate: monotone within its spread on %d of %d held-out recordings, "
              "reaches the end (mean + spread >= 0.95) on %d\n",
              monotone, recordings, reaches);
  std::printf("chosen by the inner folds (held-out pair: the grid's setting; for the "
              "defaults, the user-offset prior, the blend weight and the start τ):\n");
  for (std::size_t c = 0; c < choices.size(); ++c)
    std::printf("  pair %d: %s; offset prior %g, nearest %g, tau %g\n", pairs[c],
                describe(choices[c].setting).c_str(), choices[c].user_offset_prior,
                choices[c].beta, choices[c].tau);
  std::printf("numpy on the same protocol (issue 7): mean pose 148.4, nearest 144.4, DTW to "
              "the template 136.4, template HMM 135.4 (32 of 36), HMM + nearest 132.5 (27 of "
              "36), perfect-phase floor 120.2, with the start pose 118.3\n");
}

void hhi_tables(const std::filesystem::path& folder, Index threads) {
  const std::vector<Fold> folds = run_folds<Fold>(duet::hhi_catalogue(folder), threads, run_fold);

  std::printf("\nHHI, leave one pair out, both directions, body frame, PCA d = 6, frames 9 on: "
              "responder's mean per-joint error in mm (ratio to the mean pose)\n");
  std::printf("%-10s %5s", "", "folds");
  for (const char* name : column_names) std::printf(" %15s", name);
  std::printf("\n");
  auto print_row = [&](const std::string& label, const std::function<bool(const Fold&)>& in) {
    std::array<double, Columns> sum{};
    std::array<int, Columns> better{};
    int count = 0;
    for (const Fold& f : folds) {
      if (!in(f)) continue;
      ++count;
      for (int c = 0; c < Columns; ++c) {
        sum[static_cast<std::size_t>(c)] += f.error[static_cast<std::size_t>(c)];
        if (f.error[static_cast<std::size_t>(c)] < f.error[MeanPose])
          ++better[static_cast<std::size_t>(c)];
      }
    }
    std::printf("%-10s %5d", label.c_str(), count);
    for (int c = 0; c < Columns; ++c) {
      const double mean = sum[static_cast<std::size_t>(c)] / count;
      std::printf(" %6.1f (%5.3f×)", mean, mean / (sum[MeanPose] / count));
    }
    std::printf("\n");
    return better;
  };
  for (const char* interaction : {"waving", "shaking", "rocket", "parachute"})
    print_row(interaction, [&](const Fold& f) { return f.interaction == interaction; });
  const std::array<int, Columns> better = print_row("overall", [](const Fold&) { return true; });
  std::printf("%-10s %5s", "beats mean", "");
  for (int c = 0; c < Columns; ++c)
    std::printf(" %8d of %3zu", better[static_cast<std::size_t>(c)], folds.size());
  std::printf("\nnumpy/scikit-learn on the same protocol (issue 4): mean pose 148.4, nearest "
              "144.4, oracle 90.0 (73.5 through PCA's inverse), linear 161.5, MLP 163.5, ESN "
              "159.1, ridge CV through PCA's inverse 142.1\n");
}

}  // namespace

int main(int argc, char** argv) try {
  CLI::App app{"duet: Linear, Windowed<Mlp> and Esn on the thesis's scenarios and on HHI"};
  std::string data;
  if (const char* env = std::getenv("DUET_DATA")) data = env;
  if (data.empty()) data = "../shared/data";
  bool synthetic_only = false, phase_only = false;
  Index threads = 0;
  app.add_option("--data", data, "reference-data folder holding hhi/data4")->capture_default_str();
  app.add_flag("--synthetic-only", synthetic_only, "skip the HHI recordings");
  app.add_flag("--phase-only", phase_only, "only the phase-aware HHI table (part 3)");
  app.add_option("--threads", threads, "folds in parallel (0: one per hardware thread)");
  CLI11_PARSE(app, argc, argv);

  const std::filesystem::path folder = std::filesystem::path(data) / "hhi" / "data4";
  if (phase_only) {
    if (!std::filesystem::exists(folder)) {
      std::printf("no HHI recordings at %s (give --data)\n", folder.c_str());
      return 1;
    }
    phase_tables(folder, threads);
    return 0;
  }
  synthetic_table("Arm mirroring (thesis table 7.1)",
                  [](std::uint64_t seed) { return duet::arm_mirroring({.seed = seed}); },
                  {0.1770, 0.0871, 0.0958});
  synthetic_table("Yoga (thesis table 7.2)",
                  [](std::uint64_t seed) { return duet::yoga({.seed = seed}); },
                  {1.0257, 0.1429, 0.1865});
  synthetic_table("Defense (thesis table 7.3)",
                  [](std::uint64_t seed) { return duet::defense({.seed = seed}); },
                  {0.6003, 0.1721, 0.6963});
  if (synthetic_only) return 0;
  if (!std::filesystem::exists(folder)) {
    std::printf("\nno HHI recordings at %s: skipping part 2 (give --data)\n", folder.c_str());
    return 0;
  }
  hhi_tables(folder, threads);
  phase_tables(folder, threads);
  return 0;
} catch (const duet::Error& e) {
  std::cerr << "compare_mappers: " << e.what() << "\n";
  return 1;
}
