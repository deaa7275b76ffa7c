// The thesis's arm-mirroring interaction (4.2, 7.1), end to end.
//
// Person A raises the right arm to about 45° and lowers it; person B mirrors it with the
// left arm. duet learns B's answer from one demonstration (PCA posture spaces, a linear
// mapper over a sliding window, a kd-tree expander), then replays A at the recorded speed
// and at 0.3×, 0.5×, 2× and 2.5× — the thesis replayed its recording over 2 to 25 s — and
// prints, per speed, the thesis's error heuristic (the distance in B's posture space between
// the predicted and the recorded posture, table 7.1) and the joint-angle error. At other
// speeds the "recorded" responder is the demonstration retimed the same way.
//
// It writes SVG plots into the output folder: both posture-space trajectories (first two
// components, colour = time, thesis fig. 4.5) and the error over time (fig. 4.9).
//
//   arm_mirroring --out arm_mirroring_out [--window 10] [--smoothing 1] [--seed 7]
#include <duet/duet.hpp>

#include "svg_plot.hpp"

#include <CLI/CLI.hpp>

#include <cstdio>
#include <filesystem>
#include <iostream>
#include <numbers>
#include <string>
#include <vector>

namespace {


std::vector<double> row_of(const duet::Matrix& m, duet::Index r) {
  std::vector<double> v(static_cast<std::size_t>(m.cols()));
  for (duet::Index t = 0; t < m.cols(); ++t) v[static_cast<std::size_t>(t)] = m(r, t);
  return v;
}

duet_examples::Plot posture_space(const std::string& title, const duet::Matrix& points,
                                  const duet::Matrix* predicted) {
  duet_examples::Plot plot{title, "first component", "second component", {}};
  const duet::Index second = points.rows() > 1 ? 1 : 0;
  plot.series.push_back({row_of(points, 0), row_of(points, second), "recorded", "", true, false});
  if (predicted != nullptr)
    plot.series.push_back({row_of(*predicted, 0), row_of(*predicted, second), "predicted",
                           "#d62728", false, false});
  return plot;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"duet: learn the thesis's arm-mirroring interaction and replay it at five speeds"};
  std::string out = "arm_mirroring_out";
  duet::Index window = 10, smoothing = 1;
  std::uint64_t seed = 7;
  app.add_option("--out", out, "folder for the SVG plots")->capture_default_str();
  app.add_option("--window", window, "sliding-window length of the mapper, in frames")
      ->capture_default_str()->check(CLI::PositiveNumber);
  app.add_option("--smoothing", smoothing, "moving mean over this many user frames (thesis: 16)")
      ->capture_default_str()->check(CLI::PositiveNumber);
  app.add_option("--seed", seed, "seed of the synthetic demonstration")->capture_default_str();
  CLI11_PARSE(app, argc, argv);

  try {
    const duet::Demonstration demo = duet::arm_mirroring({.seed = seed});
    duet::InteractionModel model{
        duet::Pca{},  // the smallest dimension keeping 97% of the variance (thesis 4.3)
        duet::Windowed<duet::Linear>{{.window = window}, duet::Linear{{.ridge = 1e-4}}},
        duet::KnnExpander{{.k = 8}}};
    model.learn(demo);
    std::printf("learned from %td frames of %.0f ms: user posture space d = %td, responder d = %td\n\n",
                demo.user.size(), demo.user.frame_period * 1e3,
                model.user_reducer().dimension(), model.responder_reducer().dimension());

    std::filesystem::create_directories(out);
    constexpr double degree = std::numbers::pi / 180.0;
    duet_examples::Plot errors{"posture-space error over the interaction (thesis fig. 4.9)",
                               "fraction of the interaction", "distance in B's posture space", {}};
    std::printf("%-6s %-8s %9s %9s %9s %11s %9s %11s %10s\n", "speed", "length", "min", "max",
                "mean", "variance", "std", "joint RMS", "B peak");
    for (const double speed : {1.0, 0.3, 0.5, 2.0, 2.5}) {
      const duet::Demonstration replay{duet::retime(demo.user, speed),
                                       duet::retime(demo.responder, speed)};
      const duet::Evaluation e = model.evaluate(replay, {.smoothing = smoothing});
      const double peak = e.predicted.frames.row(5).maxCoeff() / degree;  // l_shoulder_roll
      std::printf("%-6.1f %6.1f s %9.4f %9.4f %9.4f %11.6f %9.4f %9.2f° %9.1f°\n", speed,
                  replay.user.duration(), e.posture.min, e.posture.max, e.posture.mean,
                  e.posture.variance, e.posture.standard_deviation, e.joint_rms / degree, peak);
      duet_examples::Series s;
      for (duet::Index t = 0; t < e.posture_error.size(); ++t) {
        s.x.push_back(static_cast<double>(t) / static_cast<double>(e.posture_error.size() - 1));
        s.y.push_back(e.posture_error[t]);
      }
      char label[32];
      std::snprintf(label, sizeof label, "%.1f× speed", speed);
      s.label = label;
      errors.series.push_back(std::move(s));
      if (speed == 1.0) {
        duet_examples::write_svg(posture_space("person A (user): posture space",
                                               model.user_reducer().embedding(), nullptr),
                                 out + "/user_posture_space.svg");
        duet_examples::write_svg(posture_space("person B (responder): recorded and predicted",
                                               e.recorded_points, &e.predicted_points),
                                 out + "/responder_posture_space.svg");
      }
    }
    duet_examples::write_svg(errors, out + "/error_over_time.svg");
    std::printf("\nposture-space distances are in radians of the responder's PCA space; the arm travels 45° = 0.785 rad.\n"
                "plots: %s/{user_posture_space,responder_posture_space,error_over_time}.svg\n",
                out.c_str());
  } catch (const duet::Error& e) {
    std::cerr << "arm_mirroring: " << e.what() << '\n';
    return 1;
  } catch (const std::exception& e) {
    std::cerr << "arm_mirroring: " << e.what() << '\n';
    return 1;
  }
  return 0;
}
