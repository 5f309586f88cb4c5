#include "core/predict/fresnel.h"

#include <cmath>

#include <gtest/gtest.h>
#include <glm/geometric.hpp>

namespace unscatter {
namespace {

TEST(Fresnel, NormalIncidence) {
  // ((n - 1) / (n + 1))^2 = 0.04 for n = 1.5, from either side; only rounding differs.
  EXPECT_NEAR(fresnel_reflectance(1.0, 1.5), 0.04, 1e-15);
  EXPECT_NEAR(fresnel_reflectance(1.0, 1.0 / 1.5), 0.04, 1e-15);
  EXPECT_NEAR(fresnel_transmittance(1.0, 1.5), 0.96, 1e-15);
  EXPECT_DOUBLE_EQ(fresnel_reflectance(1.0, 1.0), 0.0);
}

TEST(Fresnel, PublishedValueAt45Degrees) {
  // Air to n = 1.5 at 45 degrees: Rs = 0.0920, Rp = 0.0085, mean 0.0503 (the textbook values,
  // which carry 3-4 digits).
  EXPECT_NEAR(fresnel_reflectance(std::cos(M_PI / 4), 1.5), 0.0503, 1e-4);
}

TEST(Fresnel, BrewsterAngleLeavesOnlyThePerpendicularPart) {
  // At tan(theta_B) = n, Rp = 0 and Rs = cos^2(2 theta_B) (closed form), so R = Rs / 2.
  const double theta_b = std::atan(1.5);
  const double rs = std::pow(std::cos(2.0 * theta_b), 2.0);
  EXPECT_NEAR(fresnel_reflectance(std::cos(theta_b), 1.5), 0.5 * rs, 1e-14);
}

TEST(Fresnel, TotalInternalReflectionAboveTheCriticalAngle) {
  const double eta = 1.0 / 1.5;                            // leaving glass into air
  const double cos_critical = std::sqrt(1.0 - eta * eta);  // 41.8 degrees
  for (double delta : {1e-9, 1e-4, 0.1, 0.5}) {
    const double inside = cos_critical - delta * cos_critical;  // steeper than critical
    if (inside < 0.0) continue;
    EXPECT_TRUE(total_internal_reflection(inside, eta)) << inside;
    EXPECT_DOUBLE_EQ(fresnel_reflectance(inside, eta), 1.0) << inside;
    EXPECT_DOUBLE_EQ(fresnel_transmittance(inside, eta), 0.0) << inside;
  }
  const double below = cos_critical + 1e-3;
  EXPECT_FALSE(total_internal_reflection(below, eta));
  EXPECT_LT(fresnel_reflectance(below, eta), 1.0);
  // Entering a denser medium never reflects totally; grazing incidence reflects everything.
  EXPECT_FALSE(total_internal_reflection(0.01, 1.5));
  EXPECT_NEAR(fresnel_reflectance(0.0, 1.5), 1.0, 1e-12);
}

TEST(Fresnel, TransmittanceIsReciprocal) {
  // T(theta_i, eta) = T(theta_t, 1 / eta): the same interface crossed the other way.
  for (double cos_i = 0.05; cos_i <= 1.0; cos_i += 0.05) {
    const double sin_t = std::sqrt(1.0 - cos_i * cos_i) / 1.5;
    const double cos_t = std::sqrt(1.0 - sin_t * sin_t);
    EXPECT_NEAR(fresnel_transmittance(cos_i, 1.5), fresnel_transmittance(cos_t, 1.0 / 1.5), 1e-14);
  }
}

TEST(Fresnel, HemisphericalReflectanceMatchesPublishedValues) {
  // 2 int_0^1 R(mu) mu dmu for n = 1.5: 0.0918 from air, 0.5963 from inside (e.g. Egan &
  // Hilgeman 1979; the standard values of diffusion theory). Midpoint rule, 2e5 panels.
  auto hemispherical = [](double eta) {
    const int n = 200000;
    double sum = 0.0;
    for (int i = 0; i < n; ++i) {
      const double mu = (i + 0.5) / n;
      sum += fresnel_reflectance(mu, eta) * mu;
    }
    return 2.0 * sum / n;
  };
  EXPECT_NEAR(hemispherical(1.5), 0.0918, 2e-4);
  EXPECT_NEAR(hemispherical(1.0 / 1.5), 0.5963, 2e-4);
}

TEST(Fresnel, RefractionObeysSnell) {
  const glm::dvec3 n{0.0, 0.0, 1.0};
  for (double theta = 0.0; theta < 1.5; theta += 0.1) {
    const glm::dvec3 d{std::sin(theta), 0.0, -std::cos(theta)};  // into the surface
    const auto t = refract(d, n, 1.5);
    ASSERT_TRUE(t.has_value());
    EXPECT_NEAR(glm::length(*t), 1.0, 1e-14);
    EXPECT_NEAR(t->x * 1.5, d.x, 1e-14);  // n_i sin_i = n_t sin_t
    EXPECT_LT(t->z, 0.0);                 // continues into the medium
    // The normal's orientation does not matter.
    const auto t2 = refract(d, -n, 1.5);
    ASSERT_TRUE(t2.has_value());
    EXPECT_NEAR(glm::length(*t2 - *t), 0.0, 1e-14);
  }
  // From inside at 60 degrees (above the 41.8 degree critical angle): none.
  const glm::dvec3 up{std::sin(1.047), 0.0, std::cos(1.047)};
  EXPECT_FALSE(refract(up, n, 1.0 / 1.5).has_value());
  // Reflection mirrors the normal component only.
  const glm::dvec3 r = reflect(up, n);
  EXPECT_NEAR(r.x, up.x, 1e-15);
  EXPECT_NEAR(r.z, -up.z, 1e-15);
}

}  // namespace
}  // namespace unscatter
