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
//   compare_mappers [--data ../shared/data] [--synthetic-only] [--threads 2]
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

void hhi_tables(const std::filesystem::path& folder, Index threads) {
  const std::vector<duet::HhiRecording> catalogue = duet::hhi_catalogue(folder);
  std::vector<Fold> folds;
  for (const char* interaction : {"waving", "shaking", "rocket", "parachute"}) {
    std::vector<int> pairs;
    for (const duet::HhiRecording& r : catalogue)
      if (r.interaction == interaction &&
          std::find(pairs.begin(), pairs.end(), r.pair) == pairs.end())
        pairs.push_back(r.pair);
    for (int pair : pairs)
      for (duet::HhiDirection direction :
           {duet::HhiDirection::User1ToUser2, duet::HhiDirection::User2ToUser1})
        folds.push_back({interaction, pair, direction, {}});
  }
  const Index workers = duet::detail::worker_count(threads, static_cast<Index>(folds.size()));
  duet::detail::parallel_for(static_cast<Index>(folds.size()), workers,
                             [&](Index begin, Index end, Index) {
                               for (Index i = begin; i < end; ++i)
                                 run_fold(folds[static_cast<std::size_t>(i)], catalogue);
                             });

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
  bool synthetic_only = false;
  Index threads = 0;
  app.add_option("--data", data, "reference-data folder holding hhi/data4")->capture_default_str();
  app.add_flag("--synthetic-only", synthetic_only, "skip the HHI recordings");
  app.add_option("--threads", threads, "folds in parallel (0: one per hardware thread)");
  CLI11_PARSE(app, argc, argv);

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
  const std::filesystem::path folder = std::filesystem::path(data) / "hhi" / "data4";
  if (!std::filesystem::exists(folder)) {
    std::printf("\nno HHI recordings at %s: skipping part 2 (give --data)\n", folder.c_str());
    return 0;
  }
  hhi_tables(folder, threads);
  return 0;
} catch (const duet::Error& e) {
  std::cerr << "compare_mappers: " << e.what() << "\n";
  return 1;
}
