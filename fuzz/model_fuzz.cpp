// libFuzzer target for the model loader (duet::from_bytes), under ASan and UBSan.
//
// Input: one selector byte, then a model file. The selector's low two bits choose the type
// read: 0 a PCA model with a windowed linear mapper, a kd-tree expander and an output filter
// chain; 1 an Isomap model (neighbour projection of user frames) with an MLP; 2 a windowed
// echo state network; 3 a type-erased frame filter. With bit 2 set the checksum is repaired
// first, so mutations reach the payload parser instead of stopping at the checksum.
// model_seeds.cpp writes seeds in this form.
//
// A duet::Error is an expected rejection. Anything else escapes: another exception, a crash,
// undefined behaviour, a leak. Every model accepted must also run (a session's steps index
// only inside its matrices) and write back exactly the bytes it was read from.
#include <duet/expand/knn_expander.hpp>
#include <duet/expand/linear_expander.hpp>
#include <duet/map/esn.hpp>
#include <duet/map/linear.hpp>
#include <duet/map/mlp.hpp>
#include <duet/map/windowed.hpp>
#include <duet/model/interaction_model.hpp>
#include <duet/model/serialization.hpp>
#include <duet/reduce/isomap.hpp>
#include <duet/reduce/pca.hpp>

#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <span>
#include <vector>

namespace {

using PcaModel = duet::InteractionModel<duet::Pca, duet::Windowed<duet::Linear>, duet::KnnExpander>;
using IsomapModel =
    duet::InteractionModel<duet::Isomap, duet::Mlp, duet::LinearExpander, duet::Pca>;

void same_bytes(const std::vector<std::uint8_t>& written, std::span<const std::uint8_t> read) {
  if (written.size() != read.size() || std::memcmp(written.data(), read.data(), read.size()) != 0)
    std::abort();  // an accepted file must write back as it was read
}

template <class Model>
void run_model(std::span<const std::uint8_t> bytes) {
  const Model model = duet::from_bytes<Model>(bytes);
  same_bytes(duet::to_bytes(model), bytes);
  if (!model.learned()) return;
  auto session = model.session();
  duet::Vector user = duet::Vector::Zero(model.user_dimension());
  duet::Vector out(model.responder_dimension());
  for (int t = 0; t < 3; ++t) {
    session.step(user, out);
    user.array() += 0.25;
  }
}

void run_mapper(std::span<const std::uint8_t> bytes) {
  using M = duet::Windowed<duet::Esn>;
  const M mapper = duet::from_bytes<M>(bytes);
  same_bytes(duet::to_bytes(mapper), bytes);
  M::State state = mapper.initial_state();
  duet::Vector x = duet::Vector::Ones(mapper.input_dimension()), y(mapper.output_dimension());
  for (int t = 0; t < 3; ++t) mapper.step(state, x, y);
}

void run_filter(std::span<const std::uint8_t> bytes) {
  duet::AnyFrameFilter filter = duet::from_bytes<duet::AnyFrameFilter>(bytes);
  same_bytes(duet::to_bytes(filter), bytes);
  try {
    filter.prepare(4);  // a JointLimits for another skeleton refuses 4 channels
  } catch (const duet::Error&) {
    return;
  }
  duet::Vector x = duet::Vector::LinSpaced(4, -1.0, 2.0);
  for (int t = 0; t < 3; ++t) filter.apply(x);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 1) return 0;
  const std::uint8_t selector = data[0];
  std::vector<std::uint8_t> bytes(data + 1, data + size);
  if ((selector & 4) != 0 && bytes.size() >= 8) {
    const std::uint64_t h =
        duet::detail::fnv1a64(std::span<const std::uint8_t>(bytes).first(bytes.size() - 8));
    for (int i = 0; i < 8; ++i)
      bytes[bytes.size() - 8 + static_cast<std::size_t>(i)] = static_cast<std::uint8_t>(h >> (8 * i));
  }
  try {
    switch (selector & 3) {
      case 0: run_model<PcaModel>(bytes); break;
      case 1: run_model<IsomapModel>(bytes); break;
      case 2: run_mapper(bytes); break;
      default: run_filter(bytes); break;
    }
  } catch (const duet::Error&) {
    // an expected rejection
  }
  return 0;
}
