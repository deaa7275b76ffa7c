// A small program that uses duet as an installed or vendored package would. With the store
// component (DUET_CONSUMER_HAVE_STORE) it also keeps the learned model in a behavior store
// and checks that the stored model answers as the learned one.
#include <duet/duet.hpp>
#ifdef DUET_CONSUMER_HAVE_STORE
#include <duet/store/sqlite_store.hpp>

#include <filesystem>
#endif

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
#ifdef DUET_CONSUMER_HAVE_STORE
  const std::filesystem::path file =
      std::filesystem::temp_directory_path() / "duet_consumer_store.sqlite";
  std::filesystem::remove(file);
  double stored_error = 0.0;
  {
    duet::SqliteStore store = duet::SqliteStore::open(file);
    store.push_model("mirror", model);
    stored_error = store.get_model<decltype(model)>("mirror").evaluate(demo).posture.mean;
  }
  std::filesystem::remove(file);
  std::cout << "stored model: mean posture error " << stored_error << '\n';
  if (stored_error != e.posture.mean) return 1;
#endif
  return e.posture.mean < 0.1 ? 0 : 1;
}
