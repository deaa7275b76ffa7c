// duet example: emotion and animation filters on a learned interaction (thesis chapter 5).
//
// Learns the defense scenario (a punch, a punch and a kick, answered by a Nao robot's
// cover, cover and crouch), once plainly and once per filter: each emotion (happiness,
// sadness, anger) and each animation filter (denoise, arcs, anticipation, secondary action)
// reshapes the robot's recorded behaviour before learning, and exaggeration reshapes its
// posture-space trajectory. Every model answers the same attacker through a Session whose
// output passes the Nao's joint limits (position and velocity). For each filter the program
// prints the measured effect on the filtered recording and on the model's live response:
// mean head pitch (+ = looking down), mean absolute joint velocity, mean distance from the
// centre of the plain model's posture space, and limit violations. It writes, per filter,
// an SVG of the most-changed joints before and after (like thesis figure 5.5) and a CSV of
// the response.
//
//   emotions [--out DIR] [--seed N] [--config FILE.toml]
//
// With --config (built when toml++ is installed), the file's filters are one more row; see
// examples/emotions.toml.

#include "svg_plot.hpp"

#include <duet/duet.hpp>
#ifdef DUET_EXAMPLES_HAVE_CONFIG
#include <duet/filter/config.hpp>
#endif

#include <CLI/CLI.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <numeric>
#include <string>
#include <utility>
#include <vector>

namespace {

using duet::Index;
using duet::Matrix;
using duet::Recording;
using duet::Vector;

using Model = duet::InteractionModel<duet::Pca, duet::Esn, duet::KnnExpander>;

Model make_model() {
  // Fixed ESN settings (no search) keep the example quick; d = 3 as in the thesis (7.3).
  return Model{duet::Pca{{.dimension = 3}}, duet::Esn{{.search = {.candidates = 0}}},
               duet::KnnExpander{}};
}

// Mean distance of the frames' points from the centre of the plain model's posture space.
double mean_spread(const duet::Pca& reference, const Matrix& frames) {
  const Vector centre = reference.embedding().rowwise().mean();
  Vector point(reference.dimension());
  double sum = 0.0;
  for (Index t = 0; t < frames.cols(); ++t) {
    reference.project(frames.col(t), point);
    sum += (point - centre).norm();
  }
  return sum / static_cast<double>(frames.cols());
}

struct Effect {
  double head_pitch, speed, spread;
  Index violations;
};

Effect measure(const Recording& r, const duet::JointMap& body, const duet::Pca& reference) {
  // Head pitch: the role's value (sign × channel); speed: mean over channels and frame pairs
  // of |x(t+1) − x(t)| / period.
  return {duet::role_trajectory(r, body, duet::Role::HeadPitch).mean(),
          duet::mean_absolute_velocity(r), mean_spread(reference, r.frames),
          body.limit_violations(r.frames)};
}

// The two channels a filter changed most (mean absolute change), for the plot.
std::vector<Index> most_changed(const Recording& before, const Recording& after) {
  const Vector change = (after.frames - before.frames).cwiseAbs().rowwise().mean();
  std::vector<Index> order(static_cast<std::size_t>(change.size()));
  std::iota(order.begin(), order.end(), Index{0});
  std::stable_sort(order.begin(), order.end(),
                   [&](Index a, Index b) { return change[a] > change[b]; });
  order.resize(change[order[0]] > 0.0 ? 2 : 0);
  if (order.size() == 2 && change[order[1]] == 0.0) order.resize(1);
  return order;
}

void plot_channels(const std::string& title, const Recording& before, const Recording& after,
                   const std::filesystem::path& file) {
  duet_examples::Plot plot;
  plot.title = title;
  plot.x_label = "time (s)";
  plot.y_label = "joint angle (rad)";
  const Index frames = std::min<Index>(before.size(), 200);  // the first 10 s
  std::vector<double> time(static_cast<std::size_t>(frames));
  for (Index t = 0; t < frames; ++t)
    time[static_cast<std::size_t>(t)] = static_cast<double>(t) * before.frame_period;
  const auto row = [&](const Recording& r, Index c) {
    std::vector<double> y(static_cast<std::size_t>(frames));
    for (Index t = 0; t < frames; ++t) y[static_cast<std::size_t>(t)] = r.frames(c, t);
    return y;
  };
  const char* colours[2][2] = {{"#d62728", "#2ca02c"}, {"#ff9896", "#98df8a"}};
  int k = 0;
  for (const Index c : most_changed(before, after)) {
    const std::string& name = before.channels[static_cast<std::size_t>(c)];
    plot.series.push_back({time, row(before, c), name + " recorded", colours[k][0]});
    plot.series.push_back({time, row(after, c), name + " filtered", colours[k][1]});
    ++k;
  }
  duet_examples::write_svg(plot, file.string());
}

// A knee raise for the secondary action (thesis figure 5.6): the standing robot lifts its
// right thigh and bends the knee, and puts the leg down again, over four seconds.
Recording knee_raise(const Recording& like) {
  Recording raise = like;
  const Index hip = duet::nao_joint_index("RHipPitch"), knee = duet::nao_joint_index("RKneePitch");
  for (Index t = 0; t < raise.size(); ++t) {
    const double s = static_cast<double>(t) * like.frame_period;
    const double up = s < 4.0 ? std::sin(3.14159265358979 * s / 4.0) : 0.0;
    raise.frames(hip, t) = like.frames(hip, 0) - 0.9 * up;
    raise.frames(knee, t) = like.frames(knee, 0) + 1.2 * up;
  }
  return raise;
}

struct Row {
  std::string name;
  duet::ModelFilters filters;
};

}  // namespace

int main(int argc, char** argv) try {
  CLI::App app{"duet: emotion and animation filters on the learned defense interaction"};
  std::string out = "emotions_out";
  std::uint64_t seed = 1;
  std::string config;
  app.add_option("--out", out, "folder for the SVG plots and CSV files")->capture_default_str();
  app.add_option("--seed", seed, "seed of the synthetic defense take")->capture_default_str();
#ifdef DUET_EXAMPLES_HAVE_CONFIG
  app.add_option("--config", config, "a filter configuration file (TOML) to add as a row")
      ->check(CLI::ExistingFile);
#endif
  CLI11_PARSE(app, argc, argv);
  std::filesystem::create_directories(out);

  const duet::Demonstration take = duet::defense({.seed = seed});
  const duet::JointMap nao = duet::nao_joint_map();
  const double period = take.responder.frame_period;
  // Every response passes the robot's limits, velocity included, as on the robot.
  const duet::JointLimits limits{{.body = nao, .frame_period = period}};

  std::vector<Row> rows;
  rows.push_back({"plain", {}});
  rows.push_back({"happiness", {.responder = duet::Happiness{}}});
  rows.push_back({"sadness", {.responder = duet::Sadness{}}});
  rows.push_back({"anger", {.responder = duet::Anger{}}});
  rows.push_back({"denoise", {.responder = duet::Denoise{{.body = nao}}}});
  rows.push_back({"arcs", {.responder = duet::Arcs{{.body = nao}}}});
  rows.push_back({"anticipation", {.responder = duet::Anticipation{{.body = nao}}}});
  rows.push_back({"secondary action",
                  {.responder = duet::SecondaryAction{
                       {.body = nao,
                        .source = knee_raise(take.responder),
                        .roles = {duet::Role::RightHipPitch, duet::Role::RightKneePitch},
                        .influence = 0.2,
                        .start_seconds = 0.0,
                        .blend_seconds = 0.5,
                        .decay_seconds = 3.5}}}});
  rows.push_back({"exaggeration", {.posture = duet::Exaggeration{{.factor = 1.5}}}});
  rows.push_back({"sadness | arcs", {.responder = duet::Sadness{} | duet::Arcs{{.body = nao}}}});
#ifdef DUET_EXAMPLES_HAVE_CONFIG
  if (!config.empty()) {
    const duet::FilterConfig file = duet::read_filter_config(config);
    rows.push_back({"config file", {file.trajectory, file.posture, file.frame}});
  }
#endif

  Model plain = make_model();
  plain.learn(take);
  const duet::Pca& reference = plain.responder_reducer();

  std::printf("Defense, %lld frames at %.0f ms; responder: Nao (26 joints).\n",
              static_cast<long long>(take.responder.size()), 1000.0 * period);
  std::printf("head pitch: mean HeadPitch (rad, + = looking down); speed: mean |joint velocity| "
              "(rad/s);\nspread: mean distance from the plain model's posture-space centre; "
              "violations: values outside the Nao's limits.\n\n");
  std::printf("%-17s | %-38s | %-38s\n", "", "filtered recording", "model's response");
  std::printf("%-17s | %9s %9s %9s %8s | %9s %9s %9s %8s\n", "filter", "head", "speed",
              "spread", "viol.", "head", "speed", "spread", "viol.");
  for (Row& row : rows) {
    row.filters.output = row.filters.output.empty()
                             ? duet::AnyFrameFilter(limits)
                             : duet::AnyFrameFilter(std::move(row.filters.output) | limits);
    Model model = make_model();
    model.learn(take, row.filters);
    Recording filtered = row.filters.responder.apply(take.responder);
    if (!row.filters.posture.empty()) {
      // A posture filter acts on the learned trajectory, so its recording is the model's
      // expansion of the filtered points (what the robot would play back).
      const Matrix points = row.filters.posture.apply(model.responder_reducer().embedding());
      auto state = model.expander().initial_state();
      for (Index t = 0; t < points.cols(); ++t)
        model.expander().expand(state, points.col(t), filtered.frames.col(t));
    }
    const Recording response = model.respond(take.user);
    const Effect a = measure(filtered, nao, reference), b = measure(response, nao, reference);
    std::printf("%-17s | %9.4f %9.4f %9.4f %8lld | %9.4f %9.4f %9.4f %8lld\n", row.name.c_str(),
                a.head_pitch, a.speed, a.spread, static_cast<long long>(a.violations),
                b.head_pitch, b.speed, b.spread, static_cast<long long>(b.violations));
    std::string file = row.name;
    std::replace_if(file.begin(), file.end(), [](char c) { return c == ' ' || c == '|'; }, '_');
    if (row.name != "plain")
      plot_channels(row.name + ": the most-changed joints", take.responder, filtered,
                    std::filesystem::path(out) / (file + ".svg"));
    duet::write_csv(response, std::filesystem::path(out) / (file + ".csv"));
  }
  std::printf("\nwrote %zu SVG plots and %zu CSV files to %s\n", rows.size() - 1, rows.size(),
              out.c_str());
  return 0;
} catch (const duet::Error& e) {
  std::cerr << "emotions: " << e.what() << "\n";
  return 1;
}
