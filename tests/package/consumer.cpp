// A small program that uses duet as an installed or vendored package would.
#include <duet/duet.hpp>

#include <iostream>

int main() {
  const duet::Demonstration demo = duet::arm_mirroring({.noise_degrees = 0.0});
  duet::InteractionModel model{duet::Pca{{.dimension = 2}},
                               duet::Windowed<duet::Linear>{{.window = 4}},
                               duet::KnnExpander{{.k = 4}}};
  model.learn(demo);
  const duet::Evaluation e = model.evaluate(demo);
  std::cout << "duet " << DUET_VERSION_MAJOR << '.' << DUET_VERSION_MINOR << '.'
            << DUET_VERSION_PATCH << ": mean posture error " << e.posture.mean << '\n';
  return e.posture.mean < 0.1 ? 0 : 1;
}
