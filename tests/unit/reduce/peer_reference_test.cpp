// duet's Isomap and LLE against scikit-learn's on the same points with the same k.
//
// The reference values were produced by (Debian python3-sklearn 1.2.1, scipy 1.10):
//   env -u OPENBLAS_CORETYPE -u OPENBLAS_L2_SIZE
//       /usr/bin/python3 benchmarks/peers/reducers.py --reference
// which has duet_reduce_tool write duet's seeded manifolds (N = 1000, seed 1, noise 0), fits
// sklearn.manifold.LocallyLinearEmbedding(n_neighbors=12, n_components=2) and
// Isomap(n_neighbors=10, n_components=2) to them, and prints |Spearman| between the
// embedding's first coordinate and the true coordinate t (swiss roll, S-curve) or between the
// embedding's distance from its centroid and the polar angle θ (fishbowl: θ is the geodesic
// distance from the bottom pole, which an unrolled bowl turns into a radius).
//
// scikit-learn's default LLE eigen-solver is ARPACK with tol = 1e-6, whose eigenvectors are
// off the exact ones in the fifth digit of ρ; its dense solver (eigen_solver='dense') is
// exact. duet's LLE converges to the exact eigenvectors, so it is held to the dense values;
// against the ARPACK values it may differ by that solver's error (below 1e-4).

#include <duet/data/manifolds.hpp>
#include <duet/reduce/isomap.hpp>
#include <duet/reduce/lle.hpp>
#include <duet/reduce/quality.hpp>

#include <support/support.hpp>

#include <ostream>
#include <string>

namespace peer_reference_test {
namespace {

using duet::Matrix;
using duet::Vector;

struct Reference {
  std::string manifold;
  double sklearn_lle;        // default solver (ARPACK, tol 1e-6)
  double sklearn_lle_dense;  // exact
  double sklearn_isomap;     // default solver
};

void PrintTo(const Reference& r, std::ostream* out) { *out << r.manifold; }

const Reference references[] = {
    {"swiss_roll", 0.98717645, 0.98716566, 0.99994748},
    {"s_curve", 0.99985796, 0.99985797, 0.99996116},
    {"fishbowl", 0.36024694, 0.36018014, 0.33310226},
};

duet::ManifoldSample sample(const std::string& manifold) {
  const duet::ManifoldParams params{.points = 1000, .noise = 0.0, .seed = 1};
  if (manifold == "swiss_roll") return duet::swiss_roll(params);
  if (manifold == "s_curve") return duet::s_curve(params);
  return duet::fishbowl(params);
}

// The statistic of benchmarks/peers/reducers.py's quality().
double quality(const Matrix& embedding, const duet::ManifoldSample& s,
               const std::string& manifold) {
  const Vector truth = s.coordinates.row(0).transpose();
  if (manifold == "fishbowl") {
    const Vector centre = embedding.rowwise().mean();
    const Vector radius = (embedding.colwise() - centre).colwise().norm().transpose();
    return std::abs(duet::spearman(radius, truth));
  }
  return std::abs(duet::spearman(embedding.row(0).transpose(), truth));
}

class PeerReference : public ::testing::TestWithParam<Reference> {};

TEST_P(PeerReference, LleIsAtLeastAsGoodAsScikitLearn) {
  const Reference& r = GetParam();
  const duet::ManifoldSample s = sample(r.manifold);
  duet::Lle lle{{.k = 12, .dimension = 2}};
  lle.fit(s.points);
  const double rho = quality(lle.embedding(), s, r.manifold);
  RecordProperty("spearman", std::to_string(rho));
  EXPECT_GE(rho, r.sklearn_lle_dense - 1e-6);
  EXPECT_GE(rho, r.sklearn_lle - 1e-4);
}

TEST_P(PeerReference, IsomapIsAtLeastAsGoodAsScikitLearn) {
  const Reference& r = GetParam();
  const duet::ManifoldSample s = sample(r.manifold);
  duet::Isomap isomap{{.k = 10, .dimension = 2}};
  isomap.fit(s.points);
  const double rho = quality(isomap.embedding(), s, r.manifold);
  RecordProperty("spearman", std::to_string(rho));
  EXPECT_GE(rho, r.sklearn_isomap - 1e-6);
}

INSTANTIATE_TEST_SUITE_P(Manifolds, PeerReference, ::testing::ValuesIn(references),
                         [](const auto& test) { return test.param.manifold; });

}  // namespace
}  // namespace peer_reference_test
