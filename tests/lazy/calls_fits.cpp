// The control of static.lazy_fits: calls every fit, so that the solvers the check looks for
// are compiled here, and the check shows that it would see them (see CMakeLists.txt).
#include <duet/duet.hpp>

#include <span>

void calls_fits(const duet::Matrix& frames, std::span<const duet::Matrix> inputs,
                std::span<const duet::Matrix> outputs) {
  duet::Pca{}.fit(frames);
  duet::Isomap{}.fit(frames);
  duet::Lle{}.fit(frames);
  duet::ManifoldSculpting{}.fit(frames);
  duet::LinearExpander{}.fit(frames, frames);
  duet::Linear{}.fit(inputs, outputs);
  duet::Mlp{}.fit(inputs, outputs);
  duet::Esn{}.fit(inputs, outputs);
}
