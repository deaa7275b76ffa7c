// duet's side of benchmarks/peers/reducers.py: writes seeded test manifolds to files and
// fits a duet reducer to points read from a file, timing the fit.
//
//   duet_reduce_tool generate --manifold swiss_roll --points 1000 --seed 0 --out /tmp/roll
//     writes /tmp/roll.points.bin (3×N) and /tmp/roll.coordinates.bin (2×N)
//   duet_reduce_tool fit --method isomap --k 10 --dimension 2 --in /tmp/roll.points.bin
//                    --out /tmp/roll.isomap.bin [--landmarks 500] [--repeat 3]
//     prints one JSON line: {"method": ..., "seconds": [...], "peak_rss_mb": ...}
//
// A .bin file is two little-endian int64 (rows, columns) and then the values as
// little-endian float64, column after column (numpy: np.fromfile then reshape in 'F' order).

#include <duet/core/error.hpp>
#include <duet/data/manifolds.hpp>
#include <duet/reduce/isomap.hpp>
#include <duet/reduce/lle.hpp>
#include <duet/reduce/manifold_sculpting.hpp>

#include "matrix_file.hpp"

#include <CLI/CLI.hpp>

#include <chrono>
#include <cstdint>
#include <iostream>
#include <string>
#include <vector>

using duet::Index;
using duet::Matrix;
using peers::peak_rss_mb;
using peers::read_matrix;
using peers::write_matrix;

int main(int argc, char** argv) try {
  CLI::App app{"duet's reducers for the peer comparison (benchmarks/peers/reducers.py)"};
  app.require_subcommand(1);

  auto* generate = app.add_subcommand("generate", "write a seeded test manifold");
  std::string manifold = "swiss_roll", out;
  duet::ManifoldParams manifold_params;
  generate->add_option("--manifold", manifold, "swiss_roll, s_curve or fishbowl")
      ->check(CLI::IsMember({"swiss_roll", "s_curve", "fishbowl"}));
  generate->add_option("--points", manifold_params.points)->check(CLI::PositiveNumber);
  generate->add_option("--noise", manifold_params.noise)->check(CLI::NonNegativeNumber);
  generate->add_option("--seed", manifold_params.seed);
  generate->add_option("--out", out, "path prefix of the two files")->required();

  auto* fit = app.add_subcommand("fit", "fit a reducer to points from a file, timed");
  std::string method, in, embedding_out;
  Index k = 10, dimension = 2, landmarks = 0, repeat = 1, threads = 0;
  std::uint64_t seed = 1;
  fit->add_option("--method", method)
      ->required()
      ->check(CLI::IsMember({"lle", "isomap", "sculpting"}));
  fit->add_option("--k", k)->check(CLI::PositiveNumber);
  fit->add_option("--dimension", dimension)->check(CLI::PositiveNumber);
  fit->add_option("--landmarks", landmarks, "Isomap landmarks (0: exact)");
  fit->add_option("--seed", seed, "Manifold Sculpting seed");
  fit->add_option("--threads", threads, "0: one per hardware thread");
  fit->add_option("--repeat", repeat, "fits to time")->check(CLI::PositiveNumber);
  fit->add_option("--in", in)->required();
  fit->add_option("--out", embedding_out, "where to write the embedding");
  CLI11_PARSE(app, argc, argv);

  if (generate->parsed()) {
    const duet::ManifoldSample sample = manifold == "swiss_roll" ? duet::swiss_roll(manifold_params)
                                        : manifold == "s_curve"  ? duet::s_curve(manifold_params)
                                                                 : duet::fishbowl(manifold_params);
    write_matrix(out + ".points.bin", sample.points);
    write_matrix(out + ".coordinates.bin", sample.coordinates);
    return 0;
  }

  const Matrix points = read_matrix(in);
  Matrix embedding;
  std::vector<double> seconds;
  for (Index r = 0; r < repeat; ++r) {
    const auto start = std::chrono::steady_clock::now();
    if (method == "lle") {
      duet::Lle lle{{.k = k, .dimension = dimension, .threads = threads}};
      lle.fit(points);
      embedding = lle.embedding();
    } else if (method == "isomap") {
      duet::Isomap isomap{
          {.k = k, .dimension = dimension, .landmarks = landmarks, .threads = threads}};
      isomap.fit(points);
      embedding = isomap.embedding();
    } else {
      duet::ManifoldSculpting sculpting{{.k = k, .dimension = dimension, .seed = seed}};
      sculpting.fit(points);
      embedding = sculpting.embedding();
    }
    seconds.push_back(
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
  }
  if (!embedding_out.empty()) write_matrix(embedding_out, embedding);
  std::cout << "{\"method\": \"" << method << "\", \"points\": " << points.cols()
            << ", \"k\": " << k << ", \"seconds\": [";
  for (std::size_t i = 0; i < seconds.size(); ++i) std::cout << (i ? ", " : "") << seconds[i];
  std::cout << "], \"peak_rss_mb\": " << peak_rss_mb() << "}\n";
  return 0;
} catch (const duet::Error& e) {
  std::cerr << "duet_reduce_tool: " << e.what() << "\n";
  return 1;
}
