// model_seeds OUTDIR: writes small learned models, in the form model_fuzz.cpp reads (a
// selector byte, then the model file), as seeds for the model loader's fuzzer. The data is
// synthetic (duet::arm_mirroring at 40 frames), so every seed is a few kilobytes.
#include <duet/data/arm_mirroring.hpp>
#include <duet/expand/knn_expander.hpp>
#include <duet/expand/linear_expander.hpp>
#include <duet/filter/joint_limits.hpp>
#include <duet/filter/smoothing.hpp>
#include <duet/map/esn.hpp>
#include <duet/map/linear.hpp>
#include <duet/map/mlp.hpp>
#include <duet/map/windowed.hpp>
#include <duet/model/interaction_model.hpp>
#include <duet/model/serialization.hpp>
#include <duet/reduce/isomap.hpp>
#include <duet/reduce/pca.hpp>

#include <cstdint>
#include <cstdio>
#include <exception>
#include <stdexcept>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

namespace {

using PcaModel = duet::InteractionModel<duet::Pca, duet::Windowed<duet::Linear>, duet::KnnExpander>;
using IsomapModel =
    duet::InteractionModel<duet::Isomap, duet::Mlp, duet::LinearExpander, duet::Pca>;

// Selector bit 2 asks the fuzzer to repair the checksum after mutating (see model_fuzz.cpp).
constexpr std::uint8_t repair = 4;

void write(const std::filesystem::path& dir, const char* name, std::uint8_t selector,
           const std::vector<std::uint8_t>& bytes) {
  std::ofstream out(dir / name, std::ios::binary);
  out.put(static_cast<char>(selector));
  out.write(reinterpret_cast<const char*>(bytes.data()), static_cast<std::streamsize>(bytes.size()));
  if (!out) throw std::runtime_error("cannot write " + (dir / name).string());
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: model_seeds OUTDIR\n");
    return 2;
  }
  try {
    const std::filesystem::path dir = argv[1];
    std::filesystem::create_directories(dir);
    const duet::Demonstration demo = duet::arm_mirroring({.frames = 40});
    duet::JointMap body(duet::kinect_angle_channels());
    body.set_limit(5, {-0.2, 0.6, 2.0});
    body.bind(duet::Role::LeftShoulderRoll, 5, -1.0);
    body.exclude(0);

    PcaModel pca{duet::Pca{{.dimension = 2}}, duet::Windowed<duet::Linear>{{.window = 3}},
                 duet::KnnExpander{{.k = 4}}};
    pca.learn(demo, {.output = duet::MovingMean{{.window = 2}} | duet::OneEuro{} |
                               duet::JointLimits{{.body = body, .frame_period = 0.05}}});
    write(dir, "pca_model.seed", 0 | repair, duet::to_bytes(pca));
    write(dir, "pca_model_checked.seed", 0, duet::to_bytes(pca));
    write(dir, "pca_model_unlearned.seed", 0 | repair, duet::to_bytes(PcaModel{}));

    IsomapModel iso{duet::Isomap{{.k = 6, .dimension = 2}}, duet::Mlp{{.hidden = {3}, .max_epochs = 10}},
                    duet::LinearExpander{}, duet::Pca{{.dimension = 2}}};
    iso.learn(demo);
    write(dir, "isomap_model.seed", 1 | repair, duet::to_bytes(iso));

    const std::vector<duet::Matrix> in = {demo.user.frames.topRows(2)};
    const std::vector<duet::Matrix> out = {demo.responder.frames.topRows(2)};
    duet::Windowed<duet::Esn> esn{{.window = 2},
                                  duet::Esn{{.reservoir = 8, .washout = 2, .search = {.candidates = 0}}}};
    esn.fit(in, out);
    write(dir, "esn.seed", 2 | repair, duet::to_bytes(esn));

    const duet::AnyFrameFilter chain =
        duet::MovingMean{{.window = 3}} | (duet::OneEuro{} | duet::MovingMean{});
    write(dir, "filter_chain.seed", 3 | repair, duet::to_bytes(chain));
    const duet::AnyFrameFilter limits = duet::JointLimits{{.body = body}};
    write(dir, "joint_limits.seed", 3 | repair, duet::to_bytes(limits));
  } catch (const std::exception& e) {
    std::fprintf(stderr, "model_seeds: %s\n", e.what());
    return 1;
  }
  return 0;
}
