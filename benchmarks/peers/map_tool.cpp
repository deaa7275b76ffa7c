// duet's side of benchmarks/peers/mappers.py: writes a windowed mapping data set to files
// and fits a duet mapper to it, timing the fit and scoring it on held-out sequences.
//
//   duet_map_tool generate --out /tmp/set [--data ../shared/data] [--window 10]
//     HHI waving (user_1 → user_2, per-frame body frame, both people through Pca d = 6)
//     when the data folder has it, else synthetic defense takes; pair 4 (or take 9) is held
//     out. Writes /tmp/set.{train,test}.{x,y,lengths}.bin: x (6·w)×N windows, y 6×N, and
//     the frame count of every sequence (1×S).
//   duet_map_tool fit --mapper mlp --in /tmp/set [--hidden 32] [--solver adam] [--epochs 200]
//                    [--validation 0] [--repeat 3] [--candidates 0] [--reservoir 200] ...
//     prints one JSON line: {"mapper": ..., "seconds": [...], "error": ..., ...}; "error" is
//     the mean Euclidean distance between predicted and recorded test outputs.
//
// Matrix files are described in matrix_file.hpp.

#include <duet/data/defense.hpp>
#include <duet/filter/body_frame.hpp>
#include <duet/io/hhi.hpp>
#include <duet/map/esn.hpp>
#include <duet/map/linear.hpp>
#include <duet/map/mlp.hpp>
#include <duet/map/windowed.hpp>
#include <duet/reduce/pca.hpp>

#include "matrix_file.hpp"

#include <CLI/CLI.hpp>

#include <chrono>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <string>
#include <vector>

namespace {

using duet::Index;
using duet::Matrix;
using peers::read_matrix;
using peers::write_matrix;

struct Split {
  std::vector<Matrix> user, responder;
};

// Every sequence's frames through a Pca fitted on the training sequences.
std::vector<Matrix> project(const duet::Pca& pca, const std::vector<Matrix>& sequences) {
  std::vector<Matrix> out;
  for (const Matrix& s : sequences) {
    Matrix low(pca.dimension(), s.cols());
    for (Index t = 0; t < s.cols(); ++t) pca.project(s.col(t), low.col(t));
    out.push_back(std::move(low));
  }
  return out;
}

duet::Pca fit_pca(const std::vector<Matrix>& sequences) {
  duet::Pca pca{{.dimension = 6}};
  pca.fit(duet::detail::concatenate(sequences));
  return pca;
}

void write_set(const std::string& prefix, const std::vector<Matrix>& x,
               const std::vector<Matrix>& y, Index window) {
  std::vector<Matrix> windows;
  Matrix lengths(1, static_cast<Index>(x.size()));
  for (std::size_t i = 0; i < x.size(); ++i) {
    windows.push_back(duet::Windowed<duet::Linear>::stack(x[i], window));
    lengths(0, static_cast<Index>(i)) = static_cast<double>(x[i].cols());
  }
  write_matrix(prefix + ".x.bin", duet::detail::concatenate(windows));
  write_matrix(prefix + ".y.bin", duet::detail::concatenate(y));
  write_matrix(prefix + ".lengths.bin", lengths);
}

std::vector<Matrix> split(const Matrix& all, const Matrix& lengths) {
  std::vector<Matrix> out;
  Index at = 0;
  for (Index i = 0; i < lengths.cols(); ++i) {
    const auto n = static_cast<Index>(lengths(0, i));
    out.push_back(all.middleCols(at, n));
    at += n;
  }
  if (at != all.cols()) throw duet::FormatError("sequence lengths do not add up to the frames");
  return out;
}

// Mean Euclidean error of a mapper replayed live over every test sequence.
template <class M>
double test_error(const M& mapper, const std::vector<Matrix>& x, const std::vector<Matrix>& y) {
  auto state = mapper.initial_state();
  duet::Vector out(mapper.output_dimension());
  double total = 0.0;
  Index frames = 0;
  for (std::size_t i = 0; i < x.size(); ++i) {
    mapper.reset(state);
    for (Index t = 0; t < x[i].cols(); ++t) {
      mapper.step(state, x[i].col(t), out);
      total += (out - y[i].col(t)).norm();
      ++frames;
    }
  }
  return total / static_cast<double>(frames);
}

}  // namespace

int main(int argc, char** argv) try {
  CLI::App app{"duet's mappers for the peer comparison (benchmarks/peers/mappers.py)"};
  app.require_subcommand(1);

  auto* generate = app.add_subcommand("generate", "write a windowed mapping data set");
  std::string out, data;
  if (const char* env = std::getenv("DUET_DATA")) data = env;
  if (data.empty()) data = "../shared/data";
  Index window = 10;
  generate->add_option("--out", out, "path prefix of the files")->required();
  generate->add_option("--data", data, "the reference-data folder (holding hhi/data4)");
  generate->add_option("--window", window)->check(CLI::PositiveNumber);

  auto* fit = app.add_subcommand("fit", "fit a mapper to a data set, timed");
  std::string mapper_name, in, solver = "lbfgs";
  Index hidden = 0, epochs = 200, repeat = 1, reservoir = 200, candidates = 0, washout = 20;
  double validation = 0.0, weight_decay = 1e-4, ridge = 1e-6, spectral_radius = 0.9,
         leak_rate = 0.3, input_scaling = 1.0;
  std::uint64_t seed = 1;
  fit->add_option("--mapper", mapper_name)
      ->required()
      ->check(CLI::IsMember({"linear", "mlp", "esn"}));
  fit->add_option("--in", in, "path prefix written by generate")->required();
  fit->add_option("--hidden", hidden, "Mlp hidden units (0: automatic)");
  fit->add_option("--solver", solver)->check(CLI::IsMember({"lbfgs", "adam"}));
  fit->add_option("--epochs", epochs, "Mlp epochs or iterations")->check(CLI::PositiveNumber);
  fit->add_option("--validation", validation, "Mlp validation fraction (0: no early stop)");
  fit->add_option("--weight-decay", weight_decay);
  fit->add_option("--reservoir", reservoir)->check(CLI::PositiveNumber);
  fit->add_option("--spectral-radius", spectral_radius);
  fit->add_option("--leak-rate", leak_rate);
  fit->add_option("--input-scaling", input_scaling);
  fit->add_option("--washout", washout);
  fit->add_option("--candidates", candidates, "Esn search budget (0: settings as given)");
  fit->add_option("--ridge", ridge, "Linear and Esn ridge per frame");
  fit->add_option("--seed", seed);
  fit->add_option("--repeat", repeat, "fits to time")->check(CLI::PositiveNumber);
  CLI11_PARSE(app, argc, argv);

  if (generate->parsed()) {
    Split train, test;
    std::string source;
    const std::filesystem::path folder = std::filesystem::path(data) / "hhi" / "data4";
    if (std::filesystem::exists(folder)) {
      source = "hhi waving, pair 4 held out";
      for (const duet::HhiRecording& r : duet::hhi_catalogue(folder)) {
        if (r.interaction != "waving") continue;
        const duet::Demonstration demo = duet::read_hhi(r, duet::HhiDirection::User1ToUser2);
        Split& s = r.pair == 4 ? test : train;
        s.user.push_back(duet::to_body_frame(demo.user).first.frames);
        s.responder.push_back(duet::to_body_frame(demo.responder).first.frames);
      }
    } else {
      source = "synthetic defense, take 9 held out";
      for (std::uint64_t take = 1; take <= 9; ++take) {
        const duet::Demonstration demo = duet::defense({.seed = take});
        Split& s = take == 9 ? test : train;
        s.user.push_back(demo.user.frames);
        s.responder.push_back(demo.responder.frames);
      }
    }
    const duet::Pca user_pca = fit_pca(train.user), responder_pca = fit_pca(train.responder);
    write_set(out + ".train", project(user_pca, train.user),
              project(responder_pca, train.responder), window);
    write_set(out + ".test", project(user_pca, test.user), project(responder_pca, test.responder),
              window);
    std::cout << "{\"source\": \"" << source << "\", \"train_sequences\": " << train.user.size()
              << ", \"test_sequences\": " << test.user.size() << "}\n";
    return 0;
  }

  const std::vector<Matrix> train_x =
      split(read_matrix(in + ".train.x.bin"), read_matrix(in + ".train.lengths.bin"));
  const std::vector<Matrix> train_y =
      split(read_matrix(in + ".train.y.bin"), read_matrix(in + ".train.lengths.bin"));
  const std::vector<Matrix> test_x =
      split(read_matrix(in + ".test.x.bin"), read_matrix(in + ".test.lengths.bin"));
  const std::vector<Matrix> test_y =
      split(read_matrix(in + ".test.y.bin"), read_matrix(in + ".test.lengths.bin"));

  std::vector<double> seconds;
  double error = 0.0;
  std::string details;
  for (Index r = 0; r < repeat; ++r) {
    const auto start = std::chrono::steady_clock::now();
    if (mapper_name == "linear") {
      duet::Linear linear{{.ridge = ridge}};
      linear.fit(train_x, train_y);
      seconds.push_back(
          std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
      error = test_error(linear, test_x, test_y);
    } else if (mapper_name == "mlp") {
      duet::Mlp::Params params;
      if (hidden > 0) params.hidden = {hidden};
      params.solver = solver == "adam" ? duet::MlpSolver::Adam : duet::MlpSolver::Lbfgs;
      params.max_epochs = epochs;
      params.validation_fraction = validation;
      params.weight_decay = weight_decay;
      params.seed = seed;
      duet::Mlp mlp{params};
      const duet::MlpReport report = mlp.fit(train_x, train_y);
      seconds.push_back(
          std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
      error = test_error(mlp, test_x, test_y);
      details = ", \"epochs\": " + std::to_string(report.epochs) +
                ", \"hidden\": " + std::to_string(report.hidden.front());
    } else {
      duet::Esn::Params params;
      params.reservoir = reservoir;
      params.spectral_radius = spectral_radius;
      params.leak_rate = leak_rate;
      params.input_scaling = input_scaling;
      params.ridge = ridge;
      params.washout = washout;
      params.seed = seed;
      params.search.candidates = candidates;
      duet::Esn esn{params};
      const duet::EsnReport report = esn.fit(train_x, train_y);
      seconds.push_back(
          std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
      error = test_error(esn, test_x, test_y);
      details = ", \"spectral_radius\": " + std::to_string(report.spectral_radius) +
                ", \"leak_rate\": " + std::to_string(report.leak_rate) +
                ", \"input_scaling\": " + std::to_string(report.input_scaling) +
                ", \"ridge\": " + std::to_string(report.ridge);
    }
  }
  std::cout << "{\"mapper\": \"" << mapper_name << "\", \"frames\": "
            << duet::detail::concatenate(train_x).cols() << ", \"seconds\": [";
  for (std::size_t i = 0; i < seconds.size(); ++i) std::cout << (i ? ", " : "") << seconds[i];
  std::cout << "], \"error\": " << error << details << "}\n";
  return 0;
} catch (const duet::Error& e) {
  std::cerr << "duet_map_tool: " << e.what() << "\n";
  return 1;
}
