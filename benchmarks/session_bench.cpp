// Live-step latency and learning time of the foundation model:
// D = 24 in and out, Pca d = 6, Windowed<Linear> w = 10, KnnExpander k = 8 over 10 000 frames;
// and the live step with each mapper (Windowed<Linear>, Windowed<Mlp>, Esn, Windowed<Esn>).
//
//   build/bench/benchmarks/duet_benchmarks
//   /usr/bin/python3 benchmarks/compare.py --bench build/bench/benchmarks/duet_benchmarks
//       --benchmark-name BM_Session_StepLatency      (side by side with scikit-learn and numpy)
#include <duet/duet.hpp>

#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <vector>

namespace {

constexpr duet::Index channels = 24, latent = 6, training_frames = 10000;

// A smooth latent walk seen through a fixed 24×6 mixing plus sensor noise, as a tracked body
// moves; the responder follows the user's latent state 5 frames later through its own mixing.
duet::Demonstration interaction(duet::Index frames, std::uint64_t seed) {
  duet::Rng rng(seed);
  duet::Rng mixing_rng(12345);  // the same bodies in every take
  duet::Matrix user_mix(channels, latent), responder_mix(channels, latent);
  for (duet::Index i = 0; i < user_mix.size(); ++i) {
    user_mix.data()[i] = duet::standard_normal(mixing_rng);
    responder_mix.data()[i] = duet::standard_normal(mixing_rng);
  }
  duet::Matrix z(latent, frames);
  duet::Vector x = duet::Vector::Zero(latent), v = duet::Vector::Zero(latent);
  for (duet::Index t = 0; t < frames; ++t) {
    for (duet::Index i = 0; i < latent; ++i) v[i] = 0.95 * v[i] + 0.02 * duet::standard_normal(rng);
    x = 0.998 * x + v;
    z.col(t) = x;
  }
  duet::Demonstration demo;
  demo.user.frames = user_mix * z;
  demo.responder.frames.resize(channels, frames);
  for (duet::Index t = 0; t < frames; ++t)
    demo.responder.frames.col(t) = responder_mix * z.col(std::max<duet::Index>(0, t - 5));
  for (duet::Recording* r : {&demo.user, &demo.responder})
    for (duet::Index i = 0; i < r->frames.size(); ++i)
      r->frames.data()[i] += 0.01 * duet::standard_normal(rng);
  return demo;
}

using Model = duet::InteractionModel<duet::Pca, duet::Windowed<duet::Linear>, duet::KnnExpander>;

Model make_model(duet::Index cache = 32) {
  return Model{duet::Pca{{.dimension = latent}},
               duet::Windowed<duet::Linear>{{.window = 10}, duet::Linear{{.ridge = 1e-6}}},
               duet::KnnExpander{{.k = 8, .cache = cache}}};
}

const Model& learned(duet::Index cache) {
  static const Model cached = [] {
    Model m = make_model(32);
    m.learn(interaction(training_frames, 1));
    return m;
  }();
  static const Model uncached = [] {
    Model m = make_model(0);
    m.learn(interaction(training_frames, 1));
    return m;
  }();
  return cache > 0 ? cached : uncached;
}

// Live users. "repeat": the demonstrated interaction performed again, as the thesis's users
// did: the training user's frames replayed at a speed that drifts between 0.7× and 1.3×,
// with fresh sensor noise. "novel": a walk the model never saw (the same bodies, another
// latent trajectory), the worst case for the neighbour search: its queries lie far from
// every training point.
const duet::Matrix& live_user(bool novel) {
  static const duet::Matrix repeat = [] {
    const duet::Matrix trained = interaction(training_frames, 1).user.frames;
    duet::Rng rng(3);
    duet::Matrix frames(channels, 8000);
    double position = 0.0;
    for (duet::Index t = 0; t < frames.cols(); ++t) {
      const double speed = 1.0 + 0.3 * std::sin(static_cast<double>(t) / 150.0);
      position = std::fmod(position + speed, static_cast<double>(training_frames - 1));
      const auto left = static_cast<duet::Index>(position);
      const double f = position - static_cast<double>(left);
      frames.col(t) = (1.0 - f) * trained.col(left) + f * trained.col(left + 1);
      for (duet::Index c = 0; c < channels; ++c) frames(c, t) += 0.01 * duet::standard_normal(rng);
    }
    return frames;
  }();
  static const duet::Matrix fresh = interaction(8000, 2).user.frames;
  return novel ? fresh : repeat;
}

void BM_Session_Step(benchmark::State& state) {
  auto session = learned(state.range(0)).session();
  duet::Vector out(channels);
  const duet::Matrix& user = live_user(state.range(1) != 0);
  duet::Index t = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(session.step(user.col(t), out));
    benchmark::ClobberMemory();
    t = t + 1 == user.cols() ? 0 : t + 1;
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_Session_Step)->ArgsProduct({{32, 0}, {0, 1}})->ArgNames({"cache", "novel"});

// Per-step latency: each step timed on its own, reported as median and 99th percentile
// (counters p50_ns and p99_ns) together with the clock's own cost (clock_ns), which both
// include.
template <class Session>
void step_latency(benchmark::State& state, Session session, bool novel) {
  duet::Vector out(channels);
  const duet::Matrix& user = live_user(novel);
  std::vector<double> samples;
  samples.reserve(1 << 20);
  using Clock = std::chrono::steady_clock;
  duet::Index t = 0;
  for (auto _ : state) {
    const auto start = Clock::now();
    benchmark::DoNotOptimize(session.step(user.col(t), out));
    benchmark::ClobberMemory();
    const auto stop = Clock::now();
    if (samples.size() < samples.capacity())
      samples.push_back(std::chrono::duration<double, std::nano>(stop - start).count());
    t = t + 1 == user.cols() ? 0 : t + 1;
  }
  std::vector<double> clock(10000);
  for (double& c : clock) {
    const auto a = Clock::now();
    const auto b = Clock::now();
    c = std::chrono::duration<double, std::nano>(b - a).count();
  }
  const auto quantile = [](std::vector<double>& v, double q) {
    auto at = v.begin() + static_cast<std::ptrdiff_t>(q * static_cast<double>(v.size() - 1));
    std::nth_element(v.begin(), at, v.end());
    return *at;
  };
  state.counters["p50_ns"] = quantile(samples, 0.5);
  state.counters["p99_ns"] = quantile(samples, 0.99);
  state.counters["clock_ns"] = quantile(clock, 0.5);
}

void BM_Session_StepLatency(benchmark::State& state) {
  step_latency(state, learned(32).session(), state.range(0) != 0);
}
BENCHMARK(BM_Session_StepLatency)->Arg(0)->Arg(1)->ArgName("novel");

// The same live step with each mapper (D = 24, Pca d = 6, window w = 10, KnnExpander k = 8,
// 10 000 training frames). The Mlp trains for at most 100 epochs here: the step's cost
// depends on the network's size, not on how long it trained.
template <class Mapper>
using MapperModel = duet::InteractionModel<duet::Pca, Mapper, duet::KnnExpander>;

template <class Mapper>
const MapperModel<Mapper>& learned_with(const Mapper& mapper) {
  static const MapperModel<Mapper> model = [&] {
    MapperModel<Mapper> m{duet::Pca{{.dimension = latent}}, mapper,
                          duet::KnnExpander{{.k = 8, .cache = 32}}};
    m.learn(interaction(training_frames, 1));
    return m;
  }();
  return model;
}

void BM_Session_StepLatency_Linear(benchmark::State& state) {
  step_latency(state,
               learned_with(duet::Windowed<duet::Linear>{{.window = 10},
                                                         duet::Linear{{.ridge = 1e-6}}})
                   .session(),
               false);
}
void BM_Session_StepLatency_Mlp(benchmark::State& state) {
  step_latency(state,
               learned_with(duet::Windowed<duet::Mlp>{{.window = 10},
                                                      duet::Mlp{{.max_epochs = 100}}})
                   .session(),
               false);
}
void BM_Session_StepLatency_Esn(benchmark::State& state) {
  step_latency(state, learned_with(duet::Esn{}).session(), false);
}
void BM_Session_StepLatency_WindowedEsn(benchmark::State& state) {
  step_latency(state, learned_with(duet::Windowed<duet::Esn>{{.window = 10}}).session(), false);
}
BENCHMARK(BM_Session_StepLatency_Linear);
BENCHMARK(BM_Session_StepLatency_Mlp);
BENCHMARK(BM_Session_StepLatency_Esn);
BENCHMARK(BM_Session_StepLatency_WindowedEsn);

void BM_InteractionModel_Learn(benchmark::State& state) {
  const duet::Demonstration demo = interaction(state.range(0), 1);
  for (auto _ : state) {
    Model m = make_model();
    m.learn(demo);
    benchmark::DoNotOptimize(m.learned());
  }
  state.SetItemsProcessed(state.iterations() * state.range(0));
  state.SetComplexityN(state.range(0));
}
BENCHMARK(BM_InteractionModel_Learn)
    ->Arg(1250)
    ->Arg(2500)
    ->Arg(5000)
    ->Arg(10000)
    ->Arg(20000)
    ->Unit(benchmark::kMillisecond)
    ->Complexity();

}  // namespace
