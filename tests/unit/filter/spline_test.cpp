// Splines: values and derivatives against scipy 1.10.1 at off-knot points (and outside the
// knots), closed forms (polynomials reproduced, end conditions), the smoothing spline's
// limits (λ = 0, λ → ∞), its GCV choice against scipy's, and bad input.
//
// The reference values below were printed by
//   env -u OPENBLAS_CORETYPE -u OPENBLAS_L2_SIZE /usr/bin/python3 tests/unit/filter/spline_reference.py
// (Debian's python3-scipy 1.10.1, numpy 1.24.2) and pasted unchanged.

#include <duet/filter/spline.hpp>

#include <support/support.hpp>

#include <Eigen/Dense>

#include <cmath>
#include <functional>
#include <limits>
#include <vector>

namespace spline_test {
namespace {

using duet::AkimaSpline;
using duet::CatmullRomSpline;
using duet::CubicSpline;
using duet::SmoothingSpline;
using duet::Spline;
using duet::SplineEnd;
using duet::SplineKind;

namespace ref {
// scipy 1.10.1, numpy 1.24.2
const std::vector<double> knots_x = {0, 0.69999999999999996, 1.5, 2.1000000000000001, 3, 3.3999999999999999, 4.5999999999999996, 5};
const std::vector<double> knots_y = {0.29999999999999999, -0.20000000000000001, 1.1000000000000001, 0.80000000000000004, -0.5, 0, 1.7, 1.2};
const std::vector<double> at = {-0.5, 0.34999999999999998, 1, 2.0499999999999998, 2.8999999999999999, 3.7000000000000002, 4.9900000000000002, 5.5999999999999996};
const std::vector<double> natural_d0 = {0.83438744119314157, -0.13998403852889857, 0.23206097203483522, 0.87829181336055062, -0.48893819994422905, 0.61788453743037342, 1.2162141670044679, 0.72873673579500098};
const std::vector<double> natural_d1 = {-0.33025578217676488, -0.89522289383704634, 1.9236522098344757, -1.4909772199113307, -0.42249153666153294, 2.1118249955037469, -1.6209521392205122, 0.88698164109500244};
const std::vector<double> natural_d2 = {-4.431114601257109, 3.1017802208799763, 1.7327094763036071, -3.0744897422065498, 5.8746076455315386, -0.24421424717497708, -0.13936836789749574, 8.3621020738500107};
const std::vector<double> natural_d3 = {8.862229202514218, 8.862229202514218, -14.902836551521155, 4.8076710131825759, 10.885892296348699, -5.9228005208055983, 13.936836789750021, 13.936836789750021};
const std::vector<double> not_a_knot_d0 = {3.6830443819550034, -0.38642093942325917, 0.3148448334586611, 0.87598163951625807, -0.48915188574567126, 0.59353962160437956, 1.2239724666849887, -1.6084834743083105};
const std::vector<double> not_a_knot_d1 = {-10.332766987469061, -0.50091243362780768, 1.9227331828321135, -1.4411143276427985, -0.42553661986861302, 2.0077071425020891, -2.3647027497176385, -7.2204181167804871};
const std::vector<double> not_a_knot_d2 = {16.008535593484424, 7.12523982731852, 0.33213130025047199, -3.1922855158294139, 5.9659593850373041, -0.28618393759726635, -6.4927461278596637, -9.4276321248054273};
const std::vector<double> not_a_knot_d3 = {-10.450936195489302, -10.450936195489302, -10.450936195489296, 3.0928205121177474, 11.25450484407604, -4.8112885195832673, -4.8112885195832256, -4.8112885195832256};
const std::vector<double> clamped_d0 = {-1.6786669621492258, 0.077423846659506468, 0.15901779340159536, 0.88034696470590479, -0.48889622454851522, 0.63654876493246426, 1.2102468315474115, 2.5265219761080506};
const std::vector<double> clamped_d1 = {8.4938290925647966, -1.2430747238299817, 1.9244259882039199, -1.5352562300995503, -0.4186620606365139, 2.1918295192462862, -1.0488936644889764, 7.1232618964682244};
const std::vector<double> clamped_d2 = {-22.46262564893695, -0.44773627199194266, 2.9683910133168423, -2.9725872185643754, 5.8001149477321299, -0.21123017255291732, 4.7475729508887801, 22.046379707987313};
const std::vector<double> clamped_d3 = {25.899869855229419, 25.899869855229419, -18.829423880071701, 6.3158794693720566, 10.571135241034883, -6.7789885791785274, 28.3586996018009, 28.3586996018009};
const std::vector<double> akima_d0 = {1.6253206997084551, -0.15960000000000008, 0.2634523107061934, 0.84483005860911131, -0.53130078311847928, 0.41983389210606575, 1.225786764705882, 1.097058823529407};
const std::vector<double> akima_d1 = {-3.3887099125364433, -0.72832142857142868, 2.2087149499622356, -0.87542338879360115, -0.18502389677541942, 1.450142233059027, -2.5732843137254893, 4.887254901960759};
const std::vector<double> akima_d2 = {2.8376967930029164, 3.4220408163265308, 1.9627119524169157, -0.90120903964640098, 9.2647590754379099, 0.23807104879948521, -1.2254901960784217, 25.686274509803845};
const std::vector<double> akima_d3 = {0.687463556851311, 0.687463556851311, -24.631141427492445, 3.2458622460973228, 20.876264512992027, -0.99901791459243572, 44.11764705882343, 44.11764705882343};
const std::vector<double> flat_x = {0, 1, 2, 3, 4, 5, 6};
const std::vector<double> flat_y = {0, 0, 0, 1, 1, 1, 3};
const std::vector<double> flat_at = {0.5, 1.5, 2.5, 3.25, 4.5, 5.5};
const std::vector<double> akima_flat_d0 = {0, 0, 0.5, 1, 1, 1.625};
const std::vector<double> akima_flat_d1 = {0, 0, 1.5, 0, 0, 2.25};
const std::vector<double> akima_flat_d2 = {0, 0, 0, 0, 0, 3};
const std::vector<double> akima_flat_d3 = {0, 0, -12, 0, 0, -6};
const std::vector<double> noisy_x = {0.048800467799260824, 0.29927052635783902, 0.50245208976674272, 0.7157282208141027, 0.92862891238106504, 1.2313390209256829, 1.4853557128671997, 1.6772440310243912, 1.9278012337163468, 2.3298681784104116, 2.5243790578540781, 2.7075216322671718, 2.9895916083560228, 3.3258697909214807, 3.5636284172973678, 3.8050769660173986, 3.9827847462935644, 4.2488836829970786, 4.5282702962929706, 4.6797284340732892, 5.008895378707316, 5.2134322567248166, 5.5607441877335875, 5.6802743099699509, 6.0286690452834186, 6.3092141603724006, 6.4563709640257452, 6.8132717183062601, 7.0595512748838933, 7.1729627548272337, 7.5331992907739487, 7.6701919493738924, 8.0005382344885856, 8.2398667283481046, 8.4525204537783303, 8.7219908231320975, 9.0489944529643278, 9.2206323339847192, 9.4438461733653689, 9.781761918450929};
const std::vector<double> noisy_y = {0.52243778986652567, 0.6340052549777786, 0.30290345039569611, 0.67439428222306164, 0.47490455382683328, 0.66214947641221622, 0.71414705812798074, 0.46975766089647863, 0.81947574808816137, 0.86777951826147071, 0.98956244222662826, 0.54288237818518903, 0.51092393935179437, -0.2871641383689375, -0.5600264456511268, -0.97650435790978929, -0.81770552991971024, -1.0913111781276872, -0.78288393469089224, -0.97221462145796289, -0.67928010840152742, -0.49929954623754003, -0.45966081495125499, -0.31402230708737067, 0.031155510009659354, -0.14306640893318665, 0.0045259744210274094, 0.20263459595399022, 0.53308082670910983, 0.51101000924364537, 0.94040898601879597, 1.1259502586514427, 1.2750864953592687, 1.0951563003726452, 1.2096020926204603, 0.55719335390825619, 0.07213003424318512, -0.20213635694979895, -0.16312827495946974, -0.66581672570673645};
const std::vector<double> noisy_at = {-0.29999999999999999, 0.51000000000000001, 2.2200000000000002, 4.9000000000000004, 7.7699999999999996, 9.4000000000000004, 10.300000000000001};
const std::vector<double> smooth_0p01_d0 = {0.56977949139752826, 0.50278332600628028, 0.87229253014749331, -0.7517488408508517, 1.154909077120055, -0.25674963320354316, -1.1471065070943691};
const std::vector<double> smooth_0p01_d1 = {-0.15400516498410388, 0.031542621671158254, 0.1788074988859335, 0.59613860302988808, 0.59868919582979152, -0.922612672894779, -0.77717508776380129};
const std::vector<double> smooth_0p01_d2 = {0.53645620721831122, 1.5708312394451807, -1.6141287347547442, 0.3726171192647012, -2.0365995842948301, -0.23417618883810398, 1.1181965065944013};
const std::vector<double> smooth_0p01_d3 = {-1.5380031185251468, -9.9711818383682527, -4.2154758061741475, -3.4217253791961504, -2.3356843255023136, -11.288119194659373, 2.1576888044428841};
const std::vector<double> smooth_0p5_d0 = {0.4486789985173209, 0.56632525585250781, 0.63898639638962662, -0.75308812638665323, 0.9214710564716504, -0.10309133135027823, -1.0945827230087435};
const std::vector<double> smooth_0p5_d1 = {0.1463533752251247, 0.15285688312153828, -0.31495489823459843, 0.29133374390488553, 0.19018284942269353, -1.09126697822856, -1.0739852937248813};
const std::vector<double> smooth_0p5_d2 = {-0.01630423580856899, 0.05926949045405927, -0.80153950998272805, 0.63796526058614855, -1.0692111276389169, -0.10863056517915037, 0.14602584725828649};
const std::vector<double> smooth_0p5_d3 = {0.046743732631576052, -0.28005183740567929, -0.69185837485907697, -0.75746459477258909, -0.62370763361187187, 0.30595155283923248, 0.28177367209642057};
const std::vector<double> smooth_20_d0 = {0.80268642023403713, 0.62348578980720515, 0.21746919251283148, -0.20437517922122245, 0.2946872891243375, 0.3425925327614322, 0.31478683266584984};
const std::vector<double> smooth_20_d1 = {-0.22155597155595386, -0.22205890038883083, -0.25764782853968282, 0.057940099311461546, 0.12365974288701677, -0.029038368821463711, -0.026002982407771214};
const std::vector<double> smooth_20_d2 = {0.0035423034608825787, -0.0051866305152448722, -0.01711161825998686, 0.1828983356018139, -0.13220917676128563, -0.020125064973534279, 0.02581837888251215};
const std::vector<double> smooth_20_d3 = {-0.010155672907181668, -0.02807763634186955, 0.031964414528465213, -0.062573598523269602, -0.022463214475809679, 0.075040997152978406, 0.049819532376609743};
const double scipy_gcv_lambda = 0.025597916021165096;
const double scipy_gcv_score = 0.028557734217499051;
const double scipy_gcv_dof = 13.333868493551082;
}  // namespace ref

using Curve = std::function<double(double, int)>;

// Expects |f^(ν)(t) − ref| ≤ tol·(1 + |ref|) for ν = 0..3 at every t.
void expect_matches(const Curve& f, const std::vector<double>& at,
                    const std::vector<const std::vector<double>*>& reference, double tol) {
  for (int nu = 0; nu < 4; ++nu)
    for (std::size_t i = 0; i < at.size(); ++i) {
      const double r = (*reference[static_cast<std::size_t>(nu)])[i];
      EXPECT_NEAR(f(at[i], nu), r, tol * (1.0 + std::abs(r)))
          << "derivative " << nu << " at t = " << at[i];
    }
}

template <class S>
Curve curve(const S& s) {
  return [s](double t, int nu) { return nu == 0 ? s(t) : s.derivative(t, nu); };
}

// The interpolating kinds solve the same small, well-conditioned systems as scipy (an 8×8
// tridiagonal system, or none) in double precision; measured differences are below 4e-15
// relative. 1e-10 leaves room for other compilers and libms and still catches any wrong
// formula (a wrong end condition changes values by 1e-2 and more).
constexpr double interpolation_tol = 1e-10;

TEST(SplineTest, NaturalCubicMatchesScipy) {
  const CubicSpline s(ref::knots_x, ref::knots_y, SplineEnd::Natural);
  expect_matches(curve(s), ref::at,
                 {&ref::natural_d0, &ref::natural_d1, &ref::natural_d2, &ref::natural_d3},
                 interpolation_tol);
}

TEST(SplineTest, NotAKnotCubicMatchesScipy) {
  const CubicSpline s(ref::knots_x, ref::knots_y);  // NotAKnot is the default, as scipy's
  expect_matches(curve(s), ref::at,
                 {&ref::not_a_knot_d0, &ref::not_a_knot_d1, &ref::not_a_knot_d2,
                  &ref::not_a_knot_d3},
                 interpolation_tol);
}

TEST(SplineTest, ClampedCubicMatchesScipy) {
  const CubicSpline s(ref::knots_x, ref::knots_y, SplineEnd::Clamped, 0.5, -1.0);
  expect_matches(curve(s), ref::at,
                 {&ref::clamped_d0, &ref::clamped_d1, &ref::clamped_d2, &ref::clamped_d3},
                 interpolation_tol);
}

TEST(SplineTest, AkimaMatchesScipy) {
  const AkimaSpline s(ref::knots_x, ref::knots_y);
  expect_matches(curve(s), ref::at,
                 {&ref::akima_d0, &ref::akima_d1, &ref::akima_d2, &ref::akima_d3},
                 interpolation_tol);
}

TEST(SplineTest, AkimaMatchesScipyOnFlatStretches) {
  // Equal neighbouring secants make both Akima weights vanish; scipy then takes the mean of
  // the two secants beside the knot, and the flat parts stay exactly flat.
  const AkimaSpline s(ref::flat_x, ref::flat_y);
  expect_matches(curve(s), ref::flat_at,
                 {&ref::akima_flat_d0, &ref::akima_flat_d1, &ref::akima_flat_d2,
                  &ref::akima_flat_d3},
                 interpolation_tol);
  EXPECT_EQ(s(0.5), 0.0);
  EXPECT_EQ(s(4.5), 1.0);
}

// scipy solves the smoothing problem in a B-spline basis with an unpivoted banded solver,
// duet by Reinsch's algorithm in second derivatives: the two agree to 2e-13 relative here
// (measured, largest at λ = 20); the tolerance 1e-9 covers scipy's own conditioning, which
// grows with λ (differences of 1e-10 at λ = 1 with n = 20 in a prototype), and is still
// far below what a wrong λ convention does (λ·2 or λ/2 moves these values by 5e-2 to 0.24).
constexpr double smoothing_tol = 1e-9;

TEST(SplineTest, SmoothingSplineMatchesScipyAtAGivenLambda) {
  // make_smoothing_spline(x, y, lam) minimises Σ(y − f)² + lam·∫f''², the same objective as
  // duet's with no constant factor between the two λ (checked: these values at equal λ).
  const SmoothingSpline a(ref::noisy_x, ref::noisy_y, 0.01);
  expect_matches(curve(a), ref::noisy_at,
                 {&ref::smooth_0p01_d0, &ref::smooth_0p01_d1, &ref::smooth_0p01_d2,
                  &ref::smooth_0p01_d3},
                 smoothing_tol);
  const SmoothingSpline b(ref::noisy_x, ref::noisy_y, 0.5);
  expect_matches(curve(b), ref::noisy_at,
                 {&ref::smooth_0p5_d0, &ref::smooth_0p5_d1, &ref::smooth_0p5_d2,
                  &ref::smooth_0p5_d3},
                 smoothing_tol);
  const SmoothingSpline c(ref::noisy_x, ref::noisy_y, 20.0);
  expect_matches(curve(c), ref::noisy_at,
                 {&ref::smooth_20_d0, &ref::smooth_20_d1, &ref::smooth_20_d2,
                  &ref::smooth_20_d3},
                 smoothing_tol);
  EXPECT_EQ(c.lambda(), 20.0);
}

TEST(SplineTest, SmoothingSplineTraceMatchesTheHatMatrix) {
  // At scipy's GCV λ the reference script summed the diagonal of the hat matrix column by
  // column (fitting every unit vector): 13.333868493551082. duet gets tr A from the band of
  // (R + λQᵀQ)⁻¹; the GCV score from it must agree too. Both are sums of 40 terms of size
  // ≤ 1 computed in double: 1e-9 is generous (measured 5e-15 for tr A, 2e-17 for GCV).
  const SmoothingSpline s(ref::noisy_x, ref::noisy_y, ref::scipy_gcv_lambda);
  EXPECT_NEAR(s.effective_dof(), ref::scipy_gcv_dof, 1e-9);
  EXPECT_NEAR(s.gcv(), ref::scipy_gcv_score, 1e-9 * ref::scipy_gcv_score);
}

TEST(SplineTest, SmoothingSplineTraceMatchesABruteForceHatMatrix) {
  // Independent of scipy: A's k-th column is the fit to the k-th unit vector.
  const std::vector<double> x = {0.0, 0.3, 0.5, 1.2, 1.3, 2.0, 2.8, 3.1, 3.5, 4.4, 5.0};
  for (const double lambda : {1e-4, 0.05, 3.0, 400.0}) {
    double trace = 0.0;
    for (std::size_t k = 0; k < x.size(); ++k) {
      std::vector<double> e(x.size(), 0.0);
      e[k] = 1.0;
      trace += SmoothingSpline(x, e, lambda)(x[k]);
    }
    const SmoothingSpline s(x, std::vector<double>(x.size(), 1.0), lambda);
    // 11 terms of size ≤ 1; rounding alone is ~1e-15 each (measured at most 2.3e-14).
    EXPECT_NEAR(s.effective_dof(), trace, 1e-11) << "lambda " << lambda;
  }
}

TEST(SplineTest, GcvChoiceAgreesWithScipy) {
  const SmoothingSpline s(ref::noisy_x, ref::noisy_y);  // λ < 0: GCV
  // scipy searches λ in [0, n] on a linear scale to an absolute 1e-5 (minimize_scalar,
  // 'bounded'), so its λ ≈ 0.0256 is good to ~4e-4 relative; duet searches log λ to 1e-10
  // decades. Measured: relative difference 5.5e-5, duet's GCV score lower by 8e-12.
  EXPECT_NEAR(s.lambda(), ref::scipy_gcv_lambda, 1e-3 * ref::scipy_gcv_lambda);
  // duet's minimum is at least as good as scipy's (to rounding of the score, ~1e-15).
  EXPECT_LE(s.gcv(), ref::scipy_gcv_score * (1.0 + 1e-12));
  // And it is a minimum: GCV rises 1 % of λ either side.
  for (const double factor : {0.99, 1.01})
    EXPECT_GT(SmoothingSpline(ref::noisy_x, ref::noisy_y, s.lambda() * factor).gcv(), s.gcv());
  // The choice smooths: fewer degrees of freedom than the 40 knots, more than the line's 2.
  EXPECT_GT(s.effective_dof(), 2.0);
  EXPECT_LT(s.effective_dof(), 40.0);
}

TEST(SplineTest, GcvRecoversASmoothCurveFromNoise) {
  // 200 samples of sin with noise σ = 0.2: the GCV spline is much closer to sin than the data.
  const auto noise = support::normal(1, 200, 11);
  std::vector<double> x(200), y(200);
  for (std::size_t i = 0; i < x.size(); ++i) {
    x[i] = 0.05 * static_cast<double>(i);
    y[i] = std::sin(x[i]) + 0.2 * noise(0, static_cast<duet::Index>(i));
  }
  const SmoothingSpline s(x, y);
  double data_error = 0.0, fit_error = 0.0;
  for (std::size_t i = 0; i < x.size(); ++i) {
    data_error += std::pow(y[i] - std::sin(x[i]), 2);
    fit_error += std::pow(s(x[i]) - std::sin(x[i]), 2);
  }
  // The data's mean squared error is σ² ≈ 0.04 (measured 0.042); a linear smoother with
  // tr A degrees of freedom keeps about tr A / n of the noise variance, here 12.2 / 200 ≈ 0.06
  // of it, plus a small bias (measured ratio 0.052, λ = 0.2006). 0.15 is 2.5 times that
  // estimate; an unsmoothed fit would give 1, an oversmoothed one (the line) ~5.
  EXPECT_LT(fit_error, 0.15 * data_error) << "fit " << fit_error << " data " << data_error;
}

TEST(SplineTest, SmoothingSplineAtLambdaZeroIsTheNaturalCubicSpline) {
  const SmoothingSpline s(ref::knots_x, ref::knots_y, 0.0);
  const CubicSpline natural(ref::knots_x, ref::knots_y, SplineEnd::Natural);
  // Two different well-conditioned systems (second derivatives vs slopes) for the same
  // spline: they agree to rounding (measured 3.1e-15 relative); 1e-11 relative.
  for (const double t : ref::at)
    for (int nu = 0; nu < 4; ++nu)
      EXPECT_NEAR(s.derivative(t, nu), natural.derivative(t, nu),
                  1e-11 * (1.0 + std::abs(natural.derivative(t, nu))))
          << "t " << t << " order " << nu;
  EXPECT_EQ(s.effective_dof(), 8.0);  // A = I
}

TEST(SplineTest, SmoothingSplineTendsToTheLeastSquaresLine) {
  const auto& x = ref::noisy_x;
  const auto& y = ref::noisy_y;
  const Eigen::Index n = static_cast<Eigen::Index>(x.size());
  Eigen::MatrixXd design(n, 2);
  Eigen::VectorXd rhs(n);
  for (Eigen::Index i = 0; i < n; ++i) {
    design(i, 0) = 1.0;
    design(i, 1) = x[static_cast<std::size_t>(i)];
    rhs[i] = y[static_cast<std::size_t>(i)];
  }
  const Eigen::Vector2d line = design.colPivHouseholderQr().solve(rhs);
  const auto distance = [&](double lambda) {
    const SmoothingSpline s(x, y, lambda);
    double d = 0.0;
    for (double t = x.front(); t <= x.back(); t += 0.01)
      d = std::max(d, std::abs(s(t) - line[0] - line[1] * t));
    return d;
  };
  const double d6 = distance(1e6), d8 = distance(1e8);
  // The departure from the line is O(1/λ): 100 times λ, about 100 times closer.
  EXPECT_GT(d6 / d8, 50.0);
  EXPECT_LT(d6 / d8, 200.0);
  // Measured: 4.6e-5 at λ = 1e6, 4.6e-7 at λ = 1e8 (the data are O(1)); tr A − 2 = 9.5e-7.
  EXPECT_LT(d8, 1e-5) << "d6 " << d6 << " d8 " << d8;
  EXPECT_NEAR(SmoothingSpline(x, y, 1e8).effective_dof(), 2.0, 1e-5);
}

// ---- closed forms ---------------------------------------------------------------------

const std::vector<double> uneven = {-1.0, -0.4, 0.3, 0.9, 2.0, 2.2, 3.5};

TEST(SplineTest, NotAKnotReproducesACubicExactly) {
  const auto p = [](double t) { return 0.5 - 1.5 * t + 0.75 * t * t + 0.4 * t * t * t; };
  const auto dp = [](double t) { return -1.5 + 1.5 * t + 1.2 * t * t; };
  const auto d2p = [](double t) { return 1.5 + 2.4 * t; };
  std::vector<double> y;
  for (const double t : uneven) y.push_back(p(t));
  const CubicSpline s(uneven, y);
  // A cubic satisfies every not-a-knot condition, so the spline is that cubic: error is
  // rounding only (values up to ~25 here; 1e-11 absolute).
  for (const double t : {-1.7, -0.9, 0.0, 0.61, 1.5, 2.1, 3.0, 4.2}) {
    EXPECT_NEAR(s(t), p(t), 1e-11) << t;
    EXPECT_NEAR(s.derivative(t), dp(t), 1e-11) << t;
    EXPECT_NEAR(s.derivative(t, 2), d2p(t), 1e-10) << t;
    EXPECT_NEAR(s.derivative(t, 3), 2.4, 1e-9) << t;
  }
}

TEST(SplineTest, NotAKnotWithThreeKnotsIsTheParabolaAndWithTwoTheLine) {
  const std::vector<double> x = {0.0, 1.0, 3.0};
  const std::vector<double> y = {1.0, 0.0, 4.0};  // (t − 1)²
  const CubicSpline s(x, y);
  for (const double t : {-1.0, 0.5, 2.0, 4.0}) {
    EXPECT_NEAR(s(t), (t - 1.0) * (t - 1.0), 1e-13) << t;
    EXPECT_NEAR(s.derivative(t, 2), 2.0, 1e-12) << t;
    EXPECT_NEAR(s.derivative(t, 3), 0.0, 1e-12) << t;
  }
  const CubicSpline line(std::vector<double>{1.0, 3.0}, std::vector<double>{2.0, 6.0});
  EXPECT_NEAR(line(0.0), 0.0, 1e-14);
  EXPECT_NEAR(line(5.0), 10.0, 1e-13);
  EXPECT_NEAR(line.derivative(2.0, 2), 0.0, 1e-14);
}

TEST(SplineTest, EveryKindReproducesALine) {
  std::vector<double> y;
  for (const double t : uneven) y.push_back(2.0 - 0.75 * t);
  std::vector<Spline> all;
  for (const SplineKind kind : {SplineKind::Natural, SplineKind::NotAKnot, SplineKind::Akima,
                                SplineKind::CatmullRom})
    all.push_back(duet::make_spline(uneven, y, {.kind = kind}));
  all.push_back(duet::make_spline(
      uneven, y, {.kind = SplineKind::Clamped, .start_slope = -0.75, .end_slope = -0.75}));
  for (const double lambda : {0.0, 0.3, 1e4, -1.0})
    all.push_back(duet::make_spline(uneven, y, {.kind = SplineKind::Penalized, .lambda = lambda}));
  for (const Spline& s : all)
    for (const double t : {-2.0, -0.7, 0.0, 1.0, 2.1, 3.5, 5.0}) {
      // Rounding only: values are O(3).
      EXPECT_NEAR(s(t), 2.0 - 0.75 * t, 1e-12) << "kind " << static_cast<int>(s.kind()) << " t " << t;
      EXPECT_NEAR(s.derivative(t), -0.75, 1e-12) << "kind " << static_cast<int>(s.kind());
      EXPECT_NEAR(s.derivative(t, 2), 0.0, 1e-11) << "kind " << static_cast<int>(s.kind());
    }
}

TEST(SplineTest, InterpolatingKindsPassThroughTheKnots) {
  for (const SplineKind kind : {SplineKind::Natural, SplineKind::Clamped, SplineKind::NotAKnot,
                                SplineKind::Akima, SplineKind::CatmullRom}) {
    const Spline s = duet::make_spline(ref::knots_x, ref::knots_y,
                                       {.kind = kind, .start_slope = 1.0, .end_slope = 2.0});
    for (std::size_t i = 0; i < ref::knots_x.size(); ++i)
      EXPECT_NEAR(s(ref::knots_x[i]), ref::knots_y[i], 1e-14) << static_cast<int>(kind) << " " << i;
  }
}

TEST(SplineTest, ClampedEndsHaveTheGivenSlopesAndNaturalEndsNoCurvature) {
  const CubicSpline clamped(ref::knots_x, ref::knots_y, SplineEnd::Clamped, 2.5, -3.25);
  EXPECT_NEAR(clamped.derivative(ref::knots_x.front()), 2.5, 1e-13);
  EXPECT_NEAR(clamped.derivative(ref::knots_x.back()), -3.25, 1e-13);
  const CubicSpline natural(ref::knots_x, ref::knots_y, SplineEnd::Natural);
  EXPECT_NEAR(natural.derivative(ref::knots_x.front(), 2), 0.0, 1e-12);
  EXPECT_NEAR(natural.derivative(ref::knots_x.back(), 2), 0.0, 1e-12);
  const SmoothingSpline smooth(ref::noisy_x, ref::noisy_y, 0.5);
  EXPECT_NEAR(smooth.derivative(ref::noisy_x.front(), 2), 0.0, 1e-12);
  EXPECT_NEAR(smooth.derivative(ref::noisy_x.back(), 2), 0.0, 1e-12);
}

TEST(SplineTest, CubicSplinesAreTwiceContinuouslyDifferentiable) {
  // Just left of each interior knot, the left piece's value, slope and curvature equal the
  // right piece's at the knot up to the next derivative times δ = 1e-7.
  const double delta = 1e-7;
  for (const SplineEnd end : {SplineEnd::Natural, SplineEnd::Clamped, SplineEnd::NotAKnot}) {
    const CubicSpline s(ref::knots_x, ref::knots_y, end, 1.0, -1.0);
    for (std::size_t i = 1; i + 1 < ref::knots_x.size(); ++i) {
      const double k = ref::knots_x[i];
      for (int nu = 0; nu < 3; ++nu)
        // |f^(ν+1)| ≤ 40 on these data (see the reference tables): the change over δ is
        // ≤ 4e-6; 1e-5 bounds it.
        EXPECT_NEAR(s.derivative(k - delta, nu), s.derivative(k, nu), 1e-5)
            << "end " << static_cast<int>(end) << " knot " << i << " order " << nu;
    }
  }
}

TEST(SplineTest, CatmullRomHasTheCentralDifferenceSlopes) {
  const auto& x = ref::knots_x;
  const auto& y = ref::knots_y;
  const CatmullRomSpline s(x, y);
  const std::size_t n = x.size();
  EXPECT_NEAR(s.derivative(x[0]), (y[1] - y[0]) / (x[1] - x[0]), 1e-13);
  EXPECT_NEAR(s.derivative(x[n - 1]), (y[n - 1] - y[n - 2]) / (x[n - 1] - x[n - 2]), 1e-12);
  for (std::size_t i = 1; i + 1 < n; ++i)
    EXPECT_NEAR(s.derivative(x[i]), (y[i + 1] - y[i - 1]) / (x[i + 1] - x[i - 1]), 1e-12) << i;
  // A cubic Hermite piece at its midpoint: (y_i + y_{i+1})/2 + h·(s_i − s_{i+1})/8.
  for (std::size_t i = 0; i + 1 < n; ++i) {
    const double h = x[i + 1] - x[i];
    const double mid = 0.5 * (y[i] + y[i + 1]) +
                       h * (s.derivative(x[i]) - s.derivative(x[i + 1] - 0.0)) / 8.0;
    // derivative(x[i+1]) is the next piece's slope there, the same number (C¹).
    EXPECT_NEAR(s(x[i] + 0.5 * h), mid, 1e-13) << i;
  }
  // Local: moving one knot's value changes only the two pieces on each side of it.
  std::vector<double> moved = y;
  moved[4] += 1.0;
  const CatmullRomSpline t(x, moved);
  EXPECT_EQ(t(0.35), s(0.35));  // piece 0, three knots away from knot 4
  EXPECT_NE(t(2.5), s(2.5));    // piece 3, next to knot 4
}

// ---- the type-erased holder and edge cases -------------------------------------------

TEST(SplineTest, MakeSplineHoldsTheKindAsked) {
  const auto& x = ref::knots_x;
  const auto& y = ref::knots_y;
  const CubicSpline natural(x, y, SplineEnd::Natural);
  const AkimaSpline akima(x, y);
  const SmoothingSpline smooth(x, y, 0.2);
  const Spline a = duet::make_spline(x, y, {.kind = SplineKind::Natural});
  const Spline b = duet::make_spline(x, y, {.kind = SplineKind::Akima});
  const Spline c = duet::make_spline(x, y, {.kind = SplineKind::Penalized, .lambda = 0.2});
  const Spline d = duet::make_spline(x, y);  // the default: Penalized, λ by GCV
  EXPECT_EQ(a.kind(), SplineKind::Natural);
  EXPECT_EQ(b.kind(), SplineKind::Akima);
  EXPECT_EQ(c.kind(), SplineKind::Penalized);
  EXPECT_EQ(c.lambda(), 0.2);
  EXPECT_EQ(d.kind(), SplineKind::Penalized);
  EXPECT_EQ(d.lambda(), SmoothingSpline(x, y).lambda());
  for (const double t : ref::at) {
    EXPECT_EQ(a(t), natural(t));
    EXPECT_EQ(b.derivative(t, 2), akima.derivative(t, 2));
    EXPECT_EQ(c(t), smooth(t));
  }
  duet::Vector t(3);
  t << -0.5, 1.0, 2.9;
  const duet::Vector v = a.evaluate(t);
  ASSERT_EQ(v.size(), 3);
  for (duet::Index i = 0; i < 3; ++i) EXPECT_EQ(v[i], natural(t[i]));
}

TEST(SplineTest, EmptySplinesAreNanAndHighOrdersAreZero) {
  EXPECT_TRUE(std::isnan(Spline()(0.0)));
  EXPECT_TRUE(std::isnan(CubicSpline().derivative(1.0)));
  EXPECT_TRUE(std::isnan(SmoothingSpline()(1.0)));
  const CubicSpline s(ref::knots_x, ref::knots_y);
  EXPECT_EQ(s.derivative(1.0, 4), 0.0);
  EXPECT_EQ(s.derivative(1.0, 0), s(1.0));
  EXPECT_TRUE(std::isnan(s(std::numeric_limits<double>::quiet_NaN())));
}

TEST(SplineTest, TwoKnotsGiveTheLineForEveryKind) {
  const std::vector<double> x = {0.0, 2.0}, y = {1.0, 2.0};
  for (const SplineKind kind : {SplineKind::Natural, SplineKind::NotAKnot, SplineKind::Akima,
                                SplineKind::CatmullRom, SplineKind::Penalized}) {
    const Spline s = duet::make_spline(x, y, {.kind = kind});
    EXPECT_NEAR(s(1.0), 1.5, 1e-15) << static_cast<int>(kind);
    EXPECT_NEAR(s(3.0), 2.5, 1e-15) << static_cast<int>(kind);
  }
  // Clamped with two knots is the Hermite cubic of the given slopes.
  const CubicSpline c(x, y, SplineEnd::Clamped, 0.0, 0.0);
  EXPECT_NEAR(c(1.0), 1.5, 1e-15);
  EXPECT_NEAR(c.derivative(0.0), 0.0, 1e-15);
  EXPECT_NEAR(c.derivative(2.0), 0.0, 1e-15);
  EXPECT_NEAR(c.derivative(1.0), 0.75, 1e-15);  // 3/2 of the secant slope 0.5 at the middle
}

TEST(SplineTest, BadKnotsAreRejectedNamingTheIndex) {
  const std::vector<double> x = {0.0, 1.0, 1.0, 2.0}, y = {0.0, 1.0, 2.0, 3.0};
  EXPECT_TRUE(support::throws_with([&] { CubicSpline s(x, y); },
                                   {"CubicSpline", "x[2] is 1", "x[1] = 1", "strictly increasing"}));
  const std::vector<double> down = {0.0, 1.0, 0.5, 2.0};
  EXPECT_TRUE(support::throws_with([&] { AkimaSpline s(down, y); },
                                   {"AkimaSpline", "x[2] is 0.5", "strictly increasing"}));
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  EXPECT_TRUE(support::throws_with(
      [&] { CatmullRomSpline s(std::vector<double>{0.0, nan, 2.0}, std::vector<double>{0, 1, 2}); },
      {"CatmullRomSpline", "x[1] is nan", "finite"}));
  EXPECT_TRUE(support::throws_with(
      [&] { SmoothingSpline s(std::vector<double>{0, 1, 2}, std::vector<double>{0, 1, inf}); },
      {"SmoothingSpline", "y[2] is inf", "finite"}));
  EXPECT_TRUE(support::throws_with(
      [&] { duet::make_spline(std::vector<double>{0, 1, 2}, std::vector<double>{0, 1}); },
      {"make_spline", "x has 3 values but y has 2"}));
  EXPECT_TRUE(support::throws_with(
      [&] { duet::make_spline(std::vector<double>{0}, std::vector<double>{0}); },
      {"make_spline", "x has 1 knots (expected at least 2)"}));
  EXPECT_TRUE(support::throws_with(
      [&] { duet::make_spline(x, y, {.kind = SplineKind::Natural}); },
      {"make_spline", "x[2] is 1"}));
}

TEST(SplineTest, BadSettingsAreRejectedNamingTheField) {
  const std::vector<double> x = {0.0, 1.0, 2.0}, y = {0.0, 1.0, 0.0};
  const double nan = std::numeric_limits<double>::quiet_NaN();
  EXPECT_TRUE(support::throws_with(
      [&] { CubicSpline s(x, y, SplineEnd::Clamped, nan, 0.0); },
      {"CubicSpline", "start_slope is nan"}));
  EXPECT_TRUE(support::throws_with(
      [&] { duet::make_spline(x, y, {.kind = SplineKind::Clamped, .end_slope = nan}); },
      {"make_spline", "SplineParams::end_slope is nan"}));
  EXPECT_TRUE(support::throws_with(
      [&] { duet::make_spline(x, y, {.kind = SplineKind::Penalized, .lambda = nan}); },
      {"make_spline", "SplineParams::lambda is nan"}));
  EXPECT_TRUE(support::throws_with(
      [&] { SmoothingSpline s(x, y, std::numeric_limits<double>::infinity()); },
      {"SmoothingSpline", "lambda is inf"}));
  // A NaN slope is ignored by the ends that do not use it.
  EXPECT_NO_THROW(CubicSpline(x, y, SplineEnd::Natural, nan, nan));
}

}  // namespace
}  // namespace spline_test
