// The robot side of a live interaction (thesis 4.5, 6.5, 6.7).
//
// Learns the main example's arm-mirroring model (examples/arm_mirroring.cpp: same synthetic
// demonstration, PCA, a windowed linear mapper, a kd-tree expander), listens on a loopback
// TCP port for Kinect-style packets (14 joints × 7 floats, examples/live/protocol.hpp), runs
// a duet::Session in a fixed-rate control loop and sends back the responder's joint command.
// A client that disconnects, sends garbage or reads slowly never stops the loop
// (examples/live/server.hpp). Prints the port it listens on, and its counters at exit.
//
// The thesis learned offline and interacted later (4.5): --save-model writes the learned model
// to a model file (duet::save), and --model serves a saved one (duet::load) without learning.
//
//   live_server [--port 0] [--rate 100] [--seconds 0] [--min-confidence 0.5]
//               [--save-model FILE | --model FILE]
//   live_client --port PORT          (in another terminal)
#include "live/model.hpp"
#include "live/server.hpp"

#include <duet/model/serialization.hpp>

#include <CLI/CLI.hpp>

#include <chrono>
#include <csignal>
#include <cstdio>
#include <iostream>
#include <thread>

namespace {
volatile std::sig_atomic_t interrupted = 0;
extern "C" void on_signal(int) { interrupted = 1; }
}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"duet: serve the arm-mirroring model to a Kinect-style client over loopback TCP"};
  std::uint16_t port = 0;
  double rate = 100.0, seconds = 0.0;
  float min_confidence = 0.5f;
  duet::Index window = 10, smoothing = 1;
  std::uint64_t seed = 7;
  app.add_option("--port", port, "TCP port on 127.0.0.1 (0 = any free port)")->capture_default_str();
  app.add_option("--rate", rate, "control-loop rate in Hz")->capture_default_str()
      ->check(CLI::PositiveNumber);
  app.add_option("--seconds", seconds, "run this long, then exit (0 = until Ctrl-C)")
      ->capture_default_str()->check(CLI::NonNegativeNumber);
  app.add_option("--min-confidence", min_confidence, "joints below this confidence hold their value")
      ->capture_default_str()->check(CLI::Range(0.0, 1.0));
  app.add_option("--window", window, "sliding-window length of the mapper, in frames")
      ->capture_default_str()->check(CLI::PositiveNumber);
  app.add_option("--smoothing", smoothing, "moving mean over this many user frames (thesis: 16)")
      ->capture_default_str()->check(CLI::PositiveNumber);
  app.add_option("--seed", seed, "seed of the synthetic demonstration")->capture_default_str();
  std::string model_file, save_file;
  auto* load_option = app.add_option("--model", model_file,
                                     "serve this saved model file instead of learning one");
  app.add_option("--save-model", save_file, "write the learned model to this file")
      ->excludes(load_option);
  CLI11_PARSE(app, argc, argv);

  try {
    const auto model = model_file.empty()
                           ? duet_live::learn_arm_mirroring(seed, window)
                           : duet::load<duet_live::ArmMirroringModel>(model_file);
    if (!save_file.empty()) {
      duet::save(model, save_file);
      std::printf("saved the model to %s\n", save_file.c_str());
    }
    duet_live::ServerParams params;
    params.port = port;
    params.rate_hz = rate;
    params.min_confidence = min_confidence;
    params.session.smoothing = smoothing;
    std::signal(SIGINT, on_signal);
    std::signal(SIGTERM, on_signal);
    duet_live::Server<duet_live::ArmMirroringModel> server(
        model, duet_live::arm_mirroring_selection(), params);
    std::printf("%s: user d = %td, responder d = %td; control loop at %.0f Hz\n",
                model_file.empty() ? "learned" : "loaded", model.user_reducer().dimension(),
                model.responder_reducer().dimension(), rate);
    std::printf("listening on 127.0.0.1:%u\n", static_cast<unsigned>(server.port()));
    std::fflush(stdout);
    const auto start = std::chrono::steady_clock::now();
    while (interrupted == 0) {
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
      const std::chrono::duration<double> elapsed = std::chrono::steady_clock::now() - start;
      if (seconds > 0.0 && elapsed.count() >= seconds) break;
    }
    server.stop();
    std::printf("stopped; counters:\n");
    duet_live::print_counters(server.counters(), stdout);
  } catch (const duet::Error& e) {
    std::cerr << "live_server: " << e.what() << '\n';
    return 1;
  } catch (const std::exception& e) {
    std::cerr << "live_server: " << e.what() << '\n';
    return 1;
  }
  return 0;
}
