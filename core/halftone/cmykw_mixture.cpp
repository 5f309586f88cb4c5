#include "core/halftone/cmykw_mixture.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include <tbb/parallel_for.h>
#include <glm/common.hpp>
#include <glm/geometric.hpp>

#include "core/color/color.h"
#include "core/common/error.h"

namespace unscatter {

namespace {

// Elek et al. 2017, Eq. 4: R(a) = sum_i c_i a^p_i.
constexpr std::array<double, 5> kEq4Coefficient{0.065773, 0.201198, 0.279264, 0.251997, 0.201767};
constexpr std::array<double, 5> kEq4Power{1.569383, 6.802855, 28.61815, 142.0079, 1393.165};

// sqrt(1 - a) below which a tabulated curve's dR/da is no longer followed: diffusion theory
// makes R ~ 1 - k sqrt(1 - a) near a = 1, whose slope in a diverges there.
constexpr double kMinSqrtOneMinusAlbedo = 1e-4;

// Eq. 4 and, when `slope` is given, its derivative, from the same powers.
double eq4(double a, double* slope) {
  if (a <= 0.0) {
    if (slope) *slope = 0.0;
    return 0.0;
  }
  // One logarithm for the five powers: the table builder evaluates this millions of times.
  const double log_a = std::log(a);
  double r = 0.0, d = 0.0;
  for (size_t i = 0; i < kEq4Power.size(); ++i) {
    const double term = kEq4Coefficient[i] * std::exp(kEq4Power[i] * log_a);
    r += term;
    d += kEq4Power[i] * term;
  }
  if (slope) *slope = d / a;
  return r;
}

// sRGB encoding of a linear value and, when `slope` is given, its derivative, from one power.
double encode_srgb(double linear, double* slope) {
  if (linear <= 0.0031308) {
    if (slope) *slope = 12.92;
    return 12.92 * linear;
  }
  const double p = std::pow(linear, 1.0 / 2.4);
  if (slope) *slope = 1.055 / 2.4 * p / linear;
  return 1.055 * p - 0.055;
}

}  // namespace

// ---------------------------------------------------------------------------------------------
// ReflectanceCurve

ReflectanceCurve ReflectanceCurve::eq4() {
  return ReflectanceCurve();
}

ReflectanceCurve ReflectanceCurve::from_table(
    std::vector<std::pair<double, double>> albedo_reflectance) {
  const auto fail = [](const std::string& what) { throw Error("reflectance table: " + what); };
  if (albedo_reflectance.size() < 2) fail("needs at least two (albedo, R) pairs");
  for (size_t i = 0; i < albedo_reflectance.size(); ++i) {
    const auto [a, r] = albedo_reflectance[i];
    const std::string where = "pair " + std::to_string(i + 1);
    if (!(a >= 0.0 && a <= 1.0)) fail(where + ": albedo " + std::to_string(a) + " not in [0, 1]");
    if (!(r >= 0.0 && r <= 1.0)) fail(where + ": R " + std::to_string(r) + " not in [0, 1]");
    if (i > 0 && !(a > albedo_reflectance[i - 1].first))
      fail(where + ": albedos must increase strictly");
    if (i > 0 && r < albedo_reflectance[i - 1].second) fail(where + ": R must not decrease");
  }

  ReflectanceCurve curve;
  curve.model_ = ReflectanceModel::MonteCarlo;
  curve.table_ = std::move(albedo_reflectance);
  const size_t n = curve.table_.size();
  // Knots in increasing u = sqrt(1 - a), i.e. decreasing albedo.
  std::vector<double> x(n), y(n);
  for (size_t j = 0; j < n; ++j) {
    x[j] = std::sqrt(1.0 - curve.table_[n - 1 - j].first);
    y[j] = curve.table_[n - 1 - j].second;
  }
  // Monotone piecewise cubic Hermite slopes (Fritsch & Butland 1984, as in SciPy's PCHIP),
  // so that the interpolant never overshoots between Monte Carlo samples.
  std::vector<double> h(n - 1), delta(n - 1), d(n, 0.0);
  for (size_t k = 0; k + 1 < n; ++k) {
    h[k] = x[k + 1] - x[k];
    delta[k] = (y[k + 1] - y[k]) / h[k];
  }
  if (n == 2) {
    d[0] = d[1] = delta[0];
  } else {
    for (size_t k = 1; k + 1 < n; ++k) {
      if (delta[k - 1] * delta[k] <= 0.0) continue;
      const double w1 = 2.0 * h[k] + h[k - 1];
      const double w2 = h[k] + 2.0 * h[k - 1];
      d[k] = (w1 + w2) / (w1 / delta[k - 1] + w2 / delta[k]);
    }
    const auto end_slope = [](double h0, double h1, double d0, double d1) {
      double s = ((2.0 * h0 + h1) * d0 - h0 * d1) / (h0 + h1);
      if (s * d0 <= 0.0) return 0.0;
      if (d0 * d1 <= 0.0 && std::abs(s) > 3.0 * std::abs(d0)) return 3.0 * d0;
      return s;
    };
    d[0] = end_slope(h[0], h[1], delta[0], delta[1]);
    d[n - 1] = end_slope(h[n - 2], h[n - 3], delta[n - 2], delta[n - 3]);
  }
  curve.u_ = std::move(x);
  curve.slope_ = std::move(d);
  return curve;
}

double ReflectanceCurve::evaluate(double albedo, double* slope) const {
  if (slope) *slope = 0.0;
  if (table_.empty()) {
    if (albedo < 0.0 || albedo > 1.0)
      return ::unscatter::eq4(std::clamp(albedo, 0.0, 1.0), nullptr);
    return ::unscatter::eq4(albedo, slope);
  }
  const double u = std::sqrt(1.0 - std::clamp(albedo, 0.0, 1.0));
  const size_t n = u_.size();
  if (u <= u_.front()) return table_.back().second;
  if (u >= u_.back()) return table_.front().second;
  const size_t k = static_cast<size_t>(std::upper_bound(u_.begin(), u_.end(), u) - u_.begin()) - 1;
  const double h = u_[k + 1] - u_[k];
  const double t = (u - u_[k]) / h;
  const double y0 = table_[n - 1 - k].second;
  const double y1 = table_[n - 2 - k].second;
  const double t2 = t * t, t3 = t2 * t;
  if (slope) {
    const double dR_du = (6.0 * t2 - 6.0 * t) / h * y0 + (3.0 * t2 - 4.0 * t + 1.0) * slope_[k] +
                         (-6.0 * t2 + 6.0 * t) / h * y1 + (3.0 * t2 - 2.0 * t) * slope_[k + 1];
    *slope = -dR_du / (2.0 * std::max(u, kMinSqrtOneMinusAlbedo));
  }
  return (2.0 * t3 - 3.0 * t2 + 1.0) * y0 + (t3 - 2.0 * t2 + t) * h * slope_[k] +
         (-2.0 * t3 + 3.0 * t2) * y1 + (t3 - t2) * h * slope_[k + 1];
}

double ReflectanceCurve::operator()(double albedo) const {
  return evaluate(albedo, nullptr);
}

glm::dvec3 ReflectanceCurve::operator()(const glm::dvec3& albedo) const {
  return {(*this)(albedo.x), (*this)(albedo.y), (*this)(albedo.z)};
}

double ReflectanceCurve::derivative(double albedo) const {
  double slope = 0.0;
  evaluate(albedo, &slope);
  return slope;
}

double ReflectanceCurve::inverse(double reflectance) const {
  double lo = table_.empty() ? 0.0 : table_.front().first;
  double hi = table_.empty() ? 1.0 : table_.back().first;
  if ((*this)(lo) >= reflectance) return lo;
  if ((*this)(hi) < reflectance) return hi;
  // Invariant R(lo) < reflectance <= R(hi); halve until the doubles meet.
  for (int i = 0; i < 200; ++i) {
    const double mid = 0.5 * (lo + hi);
    if (mid <= lo || mid >= hi) break;
    if ((*this)(mid) >= reflectance)
      hi = mid;
    else
      lo = mid;
  }
  return hi;
}

glm::dvec3 ReflectanceCurve::inverse(const glm::dvec3& reflectance) const {
  return {inverse(reflectance.x), inverse(reflectance.y), inverse(reflectance.z)};
}

// ---------------------------------------------------------------------------------------------
// CmykwMixture

CmykwMixture::CmykwMixture(const PrinterProfile& profile, ReflectanceCurve curve)
    : curve_(std::move(curve)), coverage_(profile.coverage) {
  for (int i = 0; i < kMixingMaterials; ++i) {
    const Material& m = profile.material(kMixingRoles[static_cast<size_t>(i)]);
    sigma_t_[static_cast<size_t>(i)] = m.sigma_t;
    sigma_s_[static_cast<size_t>(i)] = m.sigma_s();
  }
}

std::array<glm::dvec3, kMixingMaterials> CmykwMixture::effective_fractions(
    const std::array<double, kMixingMaterials>& fractions) const {
  std::array<glm::dvec3, kMixingMaterials> e;
  if (coverage_.empty()) {
    for (size_t i = 0; i < e.size(); ++i) e[i] = glm::dvec3(fractions[i]);
    return e;
  }
  const auto inks =
      coverage_.effective_fractions({fractions[0], fractions[1], fractions[2], fractions[3]});
  glm::dvec3 sum(0.0);
  for (size_t i = 0; i < inks.size(); ++i) {
    e[i] = inks[i];
    sum += inks[i];
  }
  e[kMixingMaterials - 1] = glm::max(glm::dvec3(0.0), 1.0 - sum);
  return e;
}

glm::dvec3 CmykwMixture::albedo(const std::array<double, kMixingMaterials>& fractions) const {
  const std::array<glm::dvec3, kMixingMaterials> e = effective_fractions(fractions);
  glm::dvec3 s(0.0), t(0.0);
  for (size_t i = 0; i < fractions.size(); ++i) {
    s += e[i] * sigma_s_[i];
    t += e[i] * sigma_t_[i];
  }
  glm::dvec3 a;
  for (int c = 0; c < 3; ++c) a[c] = t[c] > 0.0 ? s[c] / t[c] : 0.0;
  return a;
}

glm::dvec3 CmykwMixture::predict_linear_rgb(
    const std::array<double, kMixingMaterials>& fractions) const {
  return curve_(albedo(fractions));
}

glm::dvec3 CmykwMixture::predict_linear_rgb(const Cmykw& fractions) const {
  std::array<double, kMixingMaterials> f;
  for (size_t i = 0; i < f.size(); ++i) f[i] = fractions[i];
  return predict_linear_rgb(f);
}

glm::dvec3 predict_mixture_rgb(const PrinterProfile& profile, const ReflectanceCurve& curve,
                               const Cmykw& fractions) {
  return CmykwMixture(profile, curve).predict_linear_rgb(fractions);
}

std::vector<Cmykw> cmykw_mixture_grid(int mixture_levels) {
  if (mixture_levels < 2) throw Error("mixture levels must be at least 2");
  const int top = mixture_levels - 1;
  const double scale = 1.0 / (static_cast<double>(top) * top);
  std::vector<Cmykw> grid;
  for (int k = 0; k <= top; ++k)
    for (int y = 0; y <= top; ++y)
      for (int m = 0; m <= top; ++m)
        for (int c = 0; c <= top; ++c) {
          // The sum test in integers keeps exact-sum mixtures such as (1,0,0,0,0).
          const int sum = c * c + m * m + y * y + k * k;
          if (sum > top * top) continue;
          grid.push_back({static_cast<float>(c * c * scale), static_cast<float>(m * m * scale),
                          static_cast<float>(y * y * scale), static_cast<float>(k * k * scale),
                          static_cast<float>((top * top - sum) * scale)});
        }
  return grid;
}

// ---------------------------------------------------------------------------------------------
// Table construction

namespace {

// Weight of total C+M+Y+K ink against half the squared gamma-RGB error: small enough to shift
// colours by ~1e-4 of the encoded range, large enough to pick one mixture among the family
// that shows the same colour (4 free fractions, 3 channels), so that neighbouring table nodes
// pick alike and trilinear interpolation between them stays meaningful.
constexpr double kInkWeight = 1e-4;
constexpr int kMaxIterations = 100;
constexpr int kFree = kMixingMaterials - 1;  // C, M, Y, K; W = 1 - their sum

using Vec4 = std::array<double, kFree>;
using Mat4 = std::array<Vec4, kFree>;

// Colour of a mixture in gamma-encoded RGB and its Jacobian with respect to C, M, Y, K.
class EncodedModel {
 public:
  explicit EncodedModel(const CmykwMixture& mixture) : mixture_(mixture) {}

  glm::dvec3 encoded(const Vec4& x, std::array<Vec4, 3>* jacobian) const {
    const auto& ss = mixture_.sigma_s();
    const auto& st = mixture_.sigma_t();
    // Effective fractions of the inks (halftone coverage) and de_i/dx_j; white the rest.
    std::array<std::array<glm::dvec3, kFree>, kFree> de;
    const std::array<glm::dvec3, kFree> e =
        mixture_.coverage().effective_fractions(x, jacobian ? &de : nullptr);
    glm::dvec3 inks(0.0);
    for (size_t i = 0; i < kFree; ++i) inks += e[i];
    glm::dvec3 out;
    for (int c = 0; c < 3; ++c) {
      const double w = 1.0 - inks[c];
      double s = w * ss[kFree][c], t = w * st[kFree][c];
      for (size_t i = 0; i < kFree; ++i) {
        s += e[i][c] * ss[i][c];
        t += e[i][c] * st[i][c];
      }
      const double a = t > 0.0 ? s / t : 0.0;
      double dR_da = 0.0, denc_dR = 0.0;
      const double linear = mixture_.curve().evaluate(a, jacobian ? &dR_da : nullptr);
      out[c] = encode_srgb(linear, jacobian ? &denc_dR : nullptr);
      if (jacobian) {
        const double chain = t > 0.0 ? denc_dR * dR_da / t : 0.0;
        for (size_t j = 0; j < kFree; ++j) {
          double sum = 0.0;
          for (size_t i = 0; i < kFree; ++i)
            sum += de[i][j][c] * ((ss[i][c] - ss[kFree][c]) - a * (st[i][c] - st[kFree][c]));
          (*jacobian)[static_cast<size_t>(c)][j] = chain * sum;
        }
      }
    }
    return out;
  }

 private:
  const CmykwMixture& mixture_;
};

double objective(const glm::dvec3& encoded, const glm::dvec3& target, const Vec4& x) {
  const glm::dvec3 r = encoded - target;
  return 0.5 * (r.x * r.x + r.y * r.y + r.z * r.z) + kInkWeight * (x[0] + x[1] + x[2] + x[3]);
}

// Solves the n x n system a z = b in place by Gaussian elimination with partial pivoting;
// false when singular.
template <size_t N>
bool solve_linear(std::array<std::array<double, N>, N>& a, std::array<double, N>& b, size_t n) {
  for (size_t col = 0; col < n; ++col) {
    size_t pivot = col;
    for (size_t row = col + 1; row < n; ++row)
      if (std::abs(a[row][col]) > std::abs(a[pivot][col])) pivot = row;
    if (std::abs(a[pivot][col]) < 1e-300) return false;
    std::swap(a[pivot], a[col]);
    std::swap(b[pivot], b[col]);
    for (size_t row = col + 1; row < n; ++row) {
      const double f = a[row][col] / a[col][col];
      for (size_t k = col; k < n; ++k) a[row][k] -= f * a[col][k];
      b[row] -= f * b[col];
    }
  }
  for (size_t col = n; col-- > 0;) {
    double v = b[col];
    for (size_t k = col + 1; k < n; ++k) v -= a[col][k] * b[k];
    b[col] = v / a[col][col];
  }
  return true;
}

// Minimises 1/2 y'Hy + q'y over the simplex {y >= 0, sum y <= 1} for a positive definite H.
// The minimiser lies in the relative interior of one of the simplex's 31 faces, where it is
// the solution of an equality-constrained system; the best feasible of those is the answer.
// Exact, with no iteration count to tune, and cheap at this size.
Vec4 minimize_on_simplex(const Mat4& H, const Vec4& q) {
  Vec4 best{0.0, 0.0, 0.0, 0.0};  // pure white: always feasible, objective 0
  double best_value = 0.0;
  constexpr double kSlack = 1e-12;
  for (unsigned mask = 1; mask < (1u << kFree); ++mask) {
    std::array<size_t, kFree> index{};
    size_t n = 0;
    for (size_t i = 0; i < kFree; ++i)
      if (mask & (1u << i)) index[n++] = i;
    for (int sum_active = 0; sum_active < 2; ++sum_active) {
      std::array<std::array<double, kFree + 1>, kFree + 1> a{};
      std::array<double, kFree + 1> b{};
      for (size_t r = 0; r < n; ++r) {
        for (size_t c = 0; c < n; ++c) a[r][c] = H[index[r]][index[c]];
        b[r] = -q[index[r]];
      }
      size_t size = n;
      if (sum_active) {
        // Lagrange multiplier row and column of sum y = 1.
        for (size_t r = 0; r < n; ++r) a[r][n] = a[n][r] = 1.0;
        b[n] = 1.0;
        size = n + 1;
      }
      if (!solve_linear(a, b, size)) continue;
      Vec4 y{0.0, 0.0, 0.0, 0.0};
      bool feasible = true;
      double sum = 0.0;
      for (size_t r = 0; r < n; ++r) {
        if (b[r] < -kSlack) feasible = false;
        y[index[r]] = std::max(0.0, b[r]);
        sum += y[index[r]];
      }
      if (!feasible || sum > 1.0 + kSlack) continue;
      if (sum > 1.0)
        for (double& v : y) v /= sum;
      double value = 0.0;
      for (size_t r = 0; r < kFree; ++r) {
        double hy = 0.0;
        for (size_t c = 0; c < kFree; ++c) hy += H[r][c] * y[c];
        value += y[r] * (0.5 * hy + q[r]);
      }
      if (value < best_value) {
        best_value = value;
        best = y;
      }
    }
  }
  return best;
}

// Projected Levenberg-Marquardt on the node's objective from a starting mixture: each step
// minimises the damped Gauss-Newton model exactly inside the simplex.
Vec4 refine_node(const EncodedModel& model, const glm::dvec3& target, Vec4 x) {
  std::array<Vec4, 3> J;
  glm::dvec3 enc = model.encoded(x, &J);
  double value = objective(enc, target, x);
  double mu = -1.0;
  for (int iteration = 0; iteration < kMaxIterations; ++iteration) {
    const glm::dvec3 r = enc - target;
    Mat4 H{};
    Vec4 g{};
    double max_diagonal = 0.0;
    for (size_t i = 0; i < kFree; ++i) {
      for (size_t k = 0; k < kFree; ++k)
        H[i][k] = J[0][i] * J[0][k] + J[1][i] * J[1][k] + J[2][i] * J[2][k];
      g[i] = J[0][i] * r.x + J[1][i] * r.y + J[2][i] * r.z + kInkWeight;
      max_diagonal = std::max(max_diagonal, H[i][i]);
    }
    if (mu < 0.0) mu = 1e-3 * max_diagonal + 1e-12;
    for (;;) {
      Mat4 damped = H;
      Vec4 q;
      for (size_t i = 0; i < kFree; ++i) damped[i][i] += mu;
      for (size_t i = 0; i < kFree; ++i) {
        double hx = 0.0;
        for (size_t k = 0; k < kFree; ++k) hx += damped[i][k] * x[k];
        q[i] = g[i] - hx;
      }
      const Vec4 y = minimize_on_simplex(damped, q);
      double step = 0.0;
      for (size_t i = 0; i < kFree; ++i) step = std::max(step, std::abs(y[i] - x[i]));
      if (step < 1e-12) return x;  // the model's minimum is where we are: converged
      std::array<Vec4, 3> J_new;
      const glm::dvec3 enc_new = model.encoded(y, &J_new);
      const double value_new = objective(enc_new, target, y);
      if (value_new < value) {
        const bool tiny = value - value_new < 1e-15 && step < 1e-9;
        x = y;
        enc = enc_new;
        J = J_new;
        value = value_new;
        mu = std::max(mu * 0.2, 1e-15);
        if (tiny) return x;
        break;
      }
      mu *= 8.0;
      if (mu > 1e12) return x;
    }
  }
  return x;
}

// The fit of the nodes to training colours (fit_nodes): the barycentric lattice of training
// mixtures has steps of 1 / (table cells per axis), at most 1 / kFitLatticeSteps (finer adds
// time, not accuracy); the fit converges in about three sweeps; a node's own colour counts as
// much as one training colour in its cells (less lets sparse cells swing).
constexpr int kFitLatticeSteps = 24;
constexpr int kFitSweeps = 3;
constexpr double kFitNodeWeight = 1.0;

// Training mixtures for the fit: every grid mixture (dense near white, where the colour moves
// fastest) plus a barycentric lattice over all five fractions, which covers the faces of the
// simplex (the gamut's boundary) evenly, where the quadratic grid has few points.
std::vector<Vec4> fit_mixtures(const std::vector<Cmykw>& grid, int lattice_steps) {
  std::vector<Vec4> out;
  out.reserve(grid.size());
  for (const Cmykw& m : grid) out.push_back({m[0], m[1], m[2], m[3]});
  const double step = 1.0 / lattice_steps;
  for (int k = 0; k <= lattice_steps; ++k)
    for (int y = 0; y + k <= lattice_steps; ++y)
      for (int m = 0; m + y + k <= lattice_steps; ++m)
        for (int c = 0; c + m + y + k <= lattice_steps; ++c)
          out.push_back({c * step, m * step, y * step, k * step});
  return out;
}

// One node's share of the fit: the sum over its training colours of half the squared gamma-RGB
// error of the interpolated mixture, plus its own colour error (weight kFitNodeWeight), the ink
// weight, and a faint pull towards the node's own solution for the directions no colour sees.
// One damped Gauss-Newton step (damped harder when it fails), taken only when that sum
// decreases, so that every update lowers the fit's total error.
template <typename Terms>
Vec4 fit_node(const EncodedModel& model, const Terms& terms, const glm::dvec3& node_target,
              const Vec4& own_solution, Vec4 v) {
  constexpr double kProximal = 1e-6;
  const auto mixture_at = [](const auto& term, const Vec4& value) {
    Vec4 x;
    for (size_t i = 0; i < kFree; ++i) x[i] = term.rest[i] + term.weight * value[i];
    return x;
  };
  const auto local_value = [&](const Vec4& at) {
    double sum = 0.0;
    for (const auto& term : terms) {
      const glm::dvec3 d = model.encoded(mixture_at(term, at), nullptr) - term.colour;
      sum += 0.5 * glm::dot(d, d);
    }
    const glm::dvec3 d = model.encoded(at, nullptr) - node_target;
    sum += 0.5 * kFitNodeWeight * glm::dot(d, d);
    for (size_t i = 0; i < kFree; ++i) {
      const double p = at[i] - own_solution[i];
      sum += kInkWeight * at[i] + 0.5 * kProximal * p * p;
    }
    return sum;
  };

  // The Gauss-Newton model at v, and the value there (the same sum as local_value).
  Mat4 H{};
  Vec4 grad{};
  double value = 0.0;
  std::array<Vec4, 3> J;
  const auto accumulate = [&](const glm::dvec3& residual, double dx_dv, double weight) {
    for (size_t i = 0; i < kFree; ++i) {
      for (size_t k = 0; k < kFree; ++k)
        H[i][k] +=
            weight * dx_dv * dx_dv * (J[0][i] * J[0][k] + J[1][i] * J[1][k] + J[2][i] * J[2][k]);
      grad[i] +=
          weight * dx_dv * (J[0][i] * residual.x + J[1][i] * residual.y + J[2][i] * residual.z);
    }
    value += 0.5 * weight * glm::dot(residual, residual);
  };
  for (const auto& term : terms)
    accumulate(model.encoded(mixture_at(term, v), &J) - term.colour, term.weight, 1.0);
  accumulate(model.encoded(v, &J) - node_target, 1.0, kFitNodeWeight);
  for (size_t i = 0; i < kFree; ++i) {
    const double p = v[i] - own_solution[i];
    H[i][i] += kProximal;
    grad[i] += kInkWeight + kProximal * p;
    value += kInkWeight * v[i] + 0.5 * kProximal * p * p;
  }

  double mu = 1e-6 * (H[0][0] + H[1][1] + H[2][2] + H[3][3]);
  for (int attempt = 0; attempt < 4; ++attempt, mu *= 100.0) {
    Mat4 damped = H;
    for (size_t i = 0; i < kFree; ++i) damped[i][i] += mu;
    Vec4 q;
    for (size_t i = 0; i < kFree; ++i) {
      double hx = 0.0;
      for (size_t k = 0; k < kFree; ++k) hx += damped[i][k] * v[k];
      q[i] = grad[i] - hx;
    }
    const Vec4 candidate = minimize_on_simplex(damped, q);
    if (local_value(candidate) < value) return candidate;
  }
  return v;
}

// Moves the node mixtures so that the table's trilinear interpolation reproduces the colours
// of in-gamut training mixtures, not only the nodes' own colours: nodes outside the gamut are
// free to take whatever mixture makes the cells they share with in-gamut colours right, which
// a node-by-node projection cannot do. Gauss-Seidel over the 8 parity classes of nodes (no two
// nodes of a class share a cell, so a class updates in parallel and deterministically); each
// node's step minimises the linearised error of the training colours in its 8 cells plus its
// own colour error, exactly, inside the simplex.
void fit_nodes(const EncodedModel& model, int table_size, const std::vector<Vec4>& mixtures,
               const std::vector<glm::dvec3>& node_targets, std::vector<Vec4>& values,
               Interrupter& interrupter) {
  const size_t n = static_cast<size_t>(table_size);
  const size_t cells = n - 1;
  const double top = static_cast<double>(cells);
  // Training colours sorted by cell.
  struct Sample {
    glm::dvec3 colour;
    std::array<size_t, 3> cell;
    std::array<double, 3> t;
  };
  std::vector<Sample> samples(mixtures.size());
  tbb::parallel_for(size_t(0), mixtures.size(), [&](size_t i) {
    Sample& s = samples[i];
    s.colour = model.encoded(mixtures[i], nullptr);
    for (int c = 0; c < 3; ++c) {
      const double p = std::clamp(s.colour[c], 0.0, 1.0) * top;
      const size_t cell = std::min(static_cast<size_t>(p), cells - 1);
      s.cell[static_cast<size_t>(c)] = cell;
      s.t[static_cast<size_t>(c)] = p - static_cast<double>(cell);
    }
  });
  const auto cell_index = [&](const std::array<size_t, 3>& c) {
    return (c[2] * cells + c[1]) * cells + c[0];
  };
  std::vector<size_t> cell_start(cells * cells * cells + 1, 0);
  for (const Sample& s : samples) ++cell_start[cell_index(s.cell) + 1];
  for (size_t i = 1; i < cell_start.size(); ++i) cell_start[i] += cell_start[i - 1];
  std::vector<size_t> order(samples.size());
  {
    std::vector<size_t> fill(cell_start.begin(), cell_start.end() - 1);
    for (size_t i = 0; i < samples.size(); ++i) order[fill[cell_index(samples[i].cell)]++] = i;
  }

  const std::vector<Vec4> initial = values;
  for (int sweep = 0; sweep < kFitSweeps; ++sweep) {
    if (interrupter.wasInterrupted(50 + 50 * sweep / kFitSweeps))
      throw CancelledError("building the CMYKW table was cancelled");
    for (size_t parity = 0; parity < 8; ++parity) {
      const size_t pr = parity & 1u, pg = (parity >> 1) & 1u, pb = (parity >> 2) & 1u;
      const size_t nr = (n - pr + 1) / 2, ng = (n - pg + 1) / 2, nb = (n - pb + 1) / 2;
      tbb::parallel_for(size_t(0), nr * ng * nb, [&](size_t index) {
        const size_t r = pr + 2 * (index % nr);
        const size_t g = pg + 2 * ((index / nr) % ng);
        const size_t b = pb + 2 * (index / (nr * ng));
        const size_t node = (b * n + g) * n + r;
        // Each training colour in the node's cells, as (mixture of the other 7 corners,
        // this node's weight, colour); the interpolated mixture is rest + weight * node.
        struct Term {
          Vec4 rest;
          double weight;
          glm::dvec3 colour;
        };
        std::vector<Term> terms;
        for (size_t cb = b > 0 ? b - 1 : 0; cb <= std::min(b, cells - 1); ++cb)
          for (size_t cg = g > 0 ? g - 1 : 0; cg <= std::min(g, cells - 1); ++cg)
            for (size_t cr = r > 0 ? r - 1 : 0; cr <= std::min(r, cells - 1); ++cr) {
              const size_t cell = (cb * cells + cg) * cells + cr;
              for (size_t o = cell_start[cell]; o < cell_start[cell + 1]; ++o) {
                const Sample& sample = samples[order[o]];
                Term term{{0.0, 0.0, 0.0, 0.0}, 0.0, sample.colour};
                for (size_t corner = 0; corner < 8; ++corner) {
                  const size_t dr = corner & 1u, dg = (corner >> 1) & 1u, db = (corner >> 2) & 1u;
                  const double w = (dr ? sample.t[0] : 1.0 - sample.t[0]) *
                                   (dg ? sample.t[1] : 1.0 - sample.t[1]) *
                                   (db ? sample.t[2] : 1.0 - sample.t[2]);
                  const size_t k = ((cb + db) * n + cg + dg) * n + cr + dr;
                  if (k == node)
                    term.weight = w;
                  else
                    for (size_t i = 0; i < kFree; ++i) term.rest[i] += w * values[k][i];
                }
                terms.push_back(term);
              }
            }
        if (terms.empty()) return;  // nothing to fit: the node keeps its own solution
        values[node] = fit_node(model, terms, node_targets[node], initial[node], values[node]);
      });
    }
  }
}

}  // namespace

CmykwTable build_cmykw_table(const PrinterProfile& profile, const ReflectanceCurve& curve,
                             int mixture_levels, int table_size, Interrupter& interrupter) {
  if (table_size < 2) throw Error("CMYKW table size must be at least 2");
  const CmykwMixture mixture(profile, curve);
  const EncodedModel model(mixture);
  const std::vector<Cmykw> grid = cmykw_mixture_grid(mixture_levels);

  // The grid's colours, struct-of-arrays for the nearest-neighbour scan.
  const size_t count = grid.size();
  std::vector<double> grid_r(count), grid_g(count), grid_b(count), grid_ink(count);
  for (size_t j = 0; j < count; ++j) {
    const Vec4 x{grid[j][0], grid[j][1], grid[j][2], grid[j][3]};
    const glm::dvec3 e = model.encoded(x, nullptr);
    grid_r[j] = e.x;
    grid_g[j] = e.y;
    grid_b[j] = e.z;
    grid_ink[j] = kInkWeight * (x[0] + x[1] + x[2] + x[3]);
  }

  const size_t n = static_cast<size_t>(table_size);
  std::vector<Vec4> values(n * n * n);
  std::vector<glm::dvec3> node_targets(n * n * n);
  const double spacing = 1.0 / (table_size - 1);

  interrupter.start("RGB -> CMYKW table");
  for (size_t b = 0; b < n; ++b) {
    if (interrupter.wasInterrupted(static_cast<int>(50 * b / n)))
      throw CancelledError("building the CMYKW table was cancelled");
    tbb::parallel_for(size_t(0), n * n, [&](size_t gr) {
      const size_t g = gr / n, r = gr % n;
      const glm::dvec3 target(static_cast<double>(r) * spacing, static_cast<double>(g) * spacing,
                              static_cast<double>(b) * spacing);
      // Nearest grid mixture under the same objective the refinement minimises; the first
      // of equals wins, so the result does not depend on scheduling.
      size_t nearest = 0;
      double nearest_value = std::numeric_limits<double>::infinity();
      for (size_t j = 0; j < count; ++j) {
        const double dr = grid_r[j] - target.x;
        const double dg = grid_g[j] - target.y;
        const double db = grid_b[j] - target.z;
        const double value = 0.5 * (dr * dr + dg * dg + db * db) + grid_ink[j];
        if (value < nearest_value) {
          nearest_value = value;
          nearest = j;
        }
      }
      const Cmykw& start = grid[nearest];
      const size_t node = (b * n + g) * n + r;
      values[node] = refine_node(model, target, {start[0], start[1], start[2], start[3]});
      node_targets[node] = model.encoded(values[node], nullptr);
    });
  }
  fit_nodes(model, table_size, fit_mixtures(grid, std::min(table_size - 1, kFitLatticeSteps)),
            node_targets, values, interrupter);

  CmykwTable table;
  table.size = table_size;
  table.nodes.resize(n * n * n);
  for (size_t node = 0; node < values.size(); ++node) {
    double sum = 0.0;
    for (size_t i = 0; i < kFree; ++i) {
      table.nodes[node][i] = static_cast<float>(values[node][i]);
      sum += values[node][i];
    }
    table.nodes[node][kFree] = static_cast<float>(std::max(0.0, 1.0 - sum));
  }
  interrupter.wasInterrupted(100);
  interrupter.end();
  return table;
}

Cmykw CmykwTable::lookup(const glm::dvec3& linear_rgb) const {
  if (size < 1 || nodes.size() != static_cast<size_t>(size) * size * size)
    throw ProfileError("the profile has no RGB -> CMYKW table");
  if (size == 1) return nodes.front();
  const glm::dvec3 encoded = linear_to_srgb(glm::clamp(linear_rgb, 0.0, 1.0));
  std::array<size_t, 3> i0;
  std::array<double, 3> t;
  const int top = size - 1;
  for (size_t c = 0; c < 3; ++c) {
    // NaN reads as 0: a corrupt solution voxel must not index outside the table.
    const double e = encoded[static_cast<int>(c)];
    const double p = std::isnan(e) ? 0.0 : std::clamp(e, 0.0, 1.0) * top;
    const int i = std::clamp(static_cast<int>(p), 0, top - 1);
    i0[c] = static_cast<size_t>(i);
    t[c] = p - i;
  }
  const size_t n = static_cast<size_t>(size);
  std::array<double, kMixingMaterials> sum{};
  for (size_t corner = 0; corner < 8; ++corner) {
    const size_t dr = corner & 1u, dg = (corner >> 1) & 1u, db = (corner >> 2) & 1u;
    const double w = (dr ? t[0] : 1.0 - t[0]) * (dg ? t[1] : 1.0 - t[1]) * (db ? t[2] : 1.0 - t[2]);
    if (w == 0.0) continue;
    const Cmykw& node = nodes[((i0[2] + db) * n + i0[1] + dg) * n + i0[0] + dr];
    for (size_t k = 0; k < sum.size(); ++k) sum[k] += w * node[k];
  }
  double total = 0.0;
  for (double v : sum) total += v;
  Cmykw out;
  for (size_t k = 0; k < sum.size(); ++k)
    out[k] = static_cast<float>(total > 0.0 ? sum[k] / total : (k + 1 == sum.size() ? 1.0 : 0.0));
  return out;
}

}  // namespace unscatter
