// The coat's outer surface of a sphere printed through the real pipeline: a sphere of radius
// r + coat, hit from inside and outside, with outward normals and sensor starts above the samples.
#include "core/predict/boundary.h"

#include <gtest/gtest.h>
#include <tbb/parallel_for.h>

#include <cmath>
#include <cstdio>
#include <glm/geometric.hpp>
#include <limits>
#include <random>

#include "core/common/error.h"
#include "core/job/job.h"
#include "formats/mesh_io.h"
#include "formats/profile_json.h"
#include "tests/test_meshes.h"
#include "tests/test_support.h"

namespace unscatter {
namespace {

constexpr double kRadius = 2.0;
constexpr double kVoxel = 25.4 / 300.0;
// The boundary is the mesh of a level set sampled at the solution voxel: within half a voxel.
constexpr double kTolerance = 0.5 * kVoxel;

class SphereBoundary : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    profile_ = new PrinterProfile(testing::shipped_profile("j750"));
    Diagnostics diagnostics;
    JobSettings settings = testing::direct_settings();
    job_ = new JobState(prepare_job(testing::make_icosphere(kRadius, glm::dvec3(0.0), 5), *profile_,
                                    settings, null_interrupter(), diagnostics));
    // The icosphere is symmetric in each axis, so its placed bounds are centred on it.
    const Bounds b = scene_bounds(job_->scene);
    centre_ = 0.5 * (b.min + b.max);
    boundary_ = new Boundary(Boundary((*job_).grid, (*profile_).clear_coat_mm));
  }
  static void TearDownTestSuite() {
    delete boundary_;
    delete job_;
    delete profile_;
  }
  static double coat() { return profile_->clear_coat_mm; }

  static inline PrinterProfile* profile_ = nullptr;
  static inline JobState* job_ = nullptr;
  static inline Boundary* boundary_ = nullptr;
  static inline glm::dvec3 centre_{0.0};
};

TEST_F(SphereBoundary, IsTheSphereGrownByTheCoat) {
  EXPECT_NEAR(coat(), 0.12, 1e-12);
  // prepare_job puts the box with its coat at the origin: the centre sits at r + coat.
  EXPECT_NEAR(centre_.x, kRadius + coat(), 1e-3);
  EXPECT_GT(boundary_->triangle_count(), 1000u);
  for (int a = 0; a < 3; ++a) {
    EXPECT_NEAR(boundary_->bounds_min()[a], centre_[a] - kRadius - coat(), kTolerance);
    EXPECT_NEAR(boundary_->bounds_max()[a], centre_[a] + kRadius + coat(), kTolerance);
  }
}

TEST_F(SphereBoundary, HitsFromTheCentreLieAtRadiusPlusCoatWithRadialOutwardNormals) {
  const double expected = kRadius + coat();
  double worst = 0.0;
  for (const glm::dvec3& d : testing::sphere_directions(4000)) {
    const auto hit = boundary_->intersect(centre_, d);
    ASSERT_TRUE(hit.has_value()) << "direction " << d.x << " " << d.y << " " << d.z;
    worst = std::max(worst, std::abs(hit->distance - expected));
    ASSERT_NEAR(hit->distance, expected, kTolerance);
    ASSERT_NEAR(glm::length(hit->normal), 1.0, 1e-9);
    ASSERT_GT(glm::dot(hit->normal, d), 0.99);  // outward = radial, leaving the object
    ASSERT_NEAR(glm::length(hit->point - (centre_ + hit->distance * d)), 0.0, 1e-9);
  }
  std::printf("[ info ] largest radius error of the boundary: %.4f mm\n", worst);
}

TEST_F(SphereBoundary, HitsFromOutsideSeeTheSameOutwardNormals) {
  const double expected = kRadius + coat();
  for (const glm::dvec3& d : testing::sphere_directions(500)) {
    const glm::dvec3 origin = centre_ + 10.0 * d;
    const auto hit = boundary_->intersect(origin, -d);
    ASSERT_TRUE(hit.has_value());
    ASSERT_NEAR(hit->distance, 10.0 - expected, kTolerance);
    // The normal does not depend on the side the ray comes from: it faces the incoming ray.
    ASSERT_GT(glm::dot(hit->normal, d), 0.99);
  }
}

TEST_F(SphereBoundary, TmaxAndTnearLimitTheSearch) {
  const glm::dvec3 d(0.0, 0.0, 1.0);
  EXPECT_FALSE(boundary_->intersect(centre_, d, kRadius).has_value());
  EXPECT_TRUE(boundary_->intersect(centre_, d, kRadius + 2.0 * coat()).has_value());
  // Beyond the far side nothing is left.
  EXPECT_FALSE(boundary_->intersect(centre_, d, 100.0, kRadius + 2.0 * coat()).has_value());
  EXPECT_FALSE(boundary_->intersect(centre_ + glm::dvec3(0, 0, 10), d).has_value());
}

TEST_F(SphereBoundary, OffsetPointsLeaveTheSurfaceWithoutSelfHits) {
  // After a refraction out, the next ray from the offset point must not find the same
  // triangle again; after a reflection back in, it must find the far side.
  int checked = 0;
  for (const glm::dvec3& d : testing::sphere_directions(300)) {
    const auto hit = boundary_->intersect(centre_, d);
    ASSERT_TRUE(hit.has_value());
    const glm::dvec3 out = Boundary::offset_from(hit->point, hit->normal, d);
    EXPECT_FALSE(boundary_->intersect(out, d).has_value());
    const glm::dvec3 back = Boundary::offset_from(hit->point, hit->normal, -d);
    const auto far = boundary_->intersect(back, -d);
    ASSERT_TRUE(far.has_value());
    EXPECT_NEAR(far->distance, 2.0 * (kRadius + coat()), 2.0 * kTolerance);
    ++checked;
  }
  EXPECT_EQ(checked, 300);
}

TEST_F(SphereBoundary, InsideAndClearanceFollowTheCoat) {
  EXPECT_TRUE(boundary_->inside(centre_));
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  const auto directions = testing::sphere_directions(200);
  for (const glm::dvec3& d : directions) {
    EXPECT_TRUE(boundary_->inside(centre_ + (kRadius + 0.5 * coat()) * d));
    EXPECT_FALSE(boundary_->inside(centre_ + (kRadius + coat() + 0.06) * d));
    EXPECT_FALSE(boundary_->inside(centre_ + (kRadius + 5.0) * d));
  }
  // The clearance never exceeds the true distance to the boundary, inside or out, and is
  // useful inside: near the boundary within one voxel of the truth (the field's margin),
  // deeper within the table's loss (seed depth plus three half diagonals of its cells).
  std::printf("[ info ] clearance at the centre %.3f mm of %.3f\n", boundary_->clearance(centre_),
              kRadius + coat());
  for (int n = 0; n < 100000; ++n) {
    const glm::dvec3 d = directions[size_t(n) % directions.size()];
    const double r = (kRadius + coat() + 0.5) * std::cbrt(unit(rng));
    const double truth = kRadius + coat() - r;
    const double clearance = boundary_->clearance(centre_ + r * d);
    ASSERT_GE(clearance, 0.0);
    ASSERT_LE(clearance, std::max(truth, 0.0) + 1e-3) << "at radius " << r;
    // The field reaches about 0.47 mm below the boundary (the job's interior band).
    const double expected = std::max(std::min(truth, 0.45) - kVoxel - 0.01, truth - 0.7);
    ASSERT_GE(clearance, expected) << "at radius " << r;
  }
}

TEST_F(SphereBoundary, SensorStartsLieOneCoatAboveTheSamples) {
  const auto& samples = job_->grid.samples;
  ASSERT_GT(samples.size(), 1000u);
  size_t fallbacks = 0;
  double worst = 0.0;
  for (const SurfaceSample& s : samples) {
    const SensorStart start = boundary_->sensor_start(s);
    if (!start.on_boundary) ++fallbacks;
    const glm::dvec3 p(s.position), n(s.normal);
    worst = std::max(worst, std::abs(start.height_mm - coat()));
    ASSERT_NEAR(start.height_mm, coat(), kTolerance);
    ASSERT_NEAR(glm::length(start.point - (p + start.height_mm * n)), 0.0, 1e-6);
    ASSERT_NEAR(glm::length(start.point - centre_), kRadius + coat(), kTolerance);
    ASSERT_GT(glm::dot(start.normal, n), 0.99);
  }
  EXPECT_EQ(fallbacks, 0u);
  std::printf("[ info ] %zu samples, largest sensor height error %.4f mm\n", samples.size(), worst);
}

TEST_F(SphereBoundary, SensorStartFallsBackAboveTheSampleWhenTheRayMisses) {
  // A sample far outside the print: its ray along +n finds no boundary.
  const glm::dvec3 p = centre_ + glm::dvec3(0, 0, 20), n(0, 0, 1);
  const SensorStart start = boundary_->sensor_start(p, n);
  EXPECT_FALSE(start.on_boundary);
  EXPECT_NEAR(glm::length(start.point - (p + coat() * n)), 0.0, 1e-12);
  EXPECT_NEAR(start.height_mm, coat(), 1e-12);
}

TEST_F(SphereBoundary, ConcurrentQueriesAgreeWithSerialOnes) {
  struct Query {
    glm::dvec3 origin, direction;
  };
  struct Answer {
    bool hit = false, inside = false, deep = false;
    double distance = 0.0;
    glm::dvec3 normal{0.0};
  };
  std::mt19937_64 rng(11);
  std::normal_distribution<double> gauss(0.0, 1.0);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  std::vector<Query> queries(20000);
  for (Query& q : queries) {
    const glm::dvec3 d = glm::normalize(glm::dvec3(gauss(rng), gauss(rng), gauss(rng)));
    const glm::dvec3 at = glm::normalize(glm::dvec3(gauss(rng), gauss(rng), gauss(rng)));
    q.origin = centre_ + (kRadius + 0.5) * std::cbrt(unit(rng)) * at;
    q.direction = d;
  }
  auto answer = [&](const Query& q) {
    Answer a;
    a.inside = boundary_->inside(q.origin);
    a.deep = boundary_->signed_distance(q.origin) < -0.01;
    if (const auto hit = boundary_->intersect(q.origin, q.direction)) {
      a.hit = true;
      a.distance = hit->distance;
      a.normal = hit->normal;
    }
    return a;
  };
  std::vector<Answer> serial(queries.size()), parallel(queries.size());
  for (size_t i = 0; i < queries.size(); ++i) serial[i] = answer(queries[i]);
  tbb::parallel_for(size_t(0), queries.size(), [&](size_t i) { parallel[i] = answer(queries[i]); });
  size_t hits = 0;
  for (size_t i = 0; i < queries.size(); ++i) {
    ASSERT_EQ(serial[i].hit, parallel[i].hit) << i;
    ASSERT_EQ(serial[i].inside, parallel[i].inside) << i;
    ASSERT_EQ(serial[i].distance, parallel[i].distance) << i;
    ASSERT_EQ(serial[i].normal, parallel[i].normal) << i;
    if (serial[i].hit) ++hits;
    // A ray from inside always leaves (away from where the SDF and its mesh may differ).
    if (serial[i].deep) {
      ASSERT_TRUE(serial[i].hit) << i;
    }
  }
  EXPECT_GT(hits, queries.size() / 2);
}

TEST_F(SphereBoundary, MovesKeepTheScene) {
  Boundary moved = Boundary((*job_).grid, (*profile_).clear_coat_mm);
  Boundary other(std::move(moved));
  const auto hit = other.intersect(centre_, glm::dvec3(1, 0, 0));
  ASSERT_TRUE(hit.has_value());
  EXPECT_NEAR(hit->distance, kRadius + coat(), kTolerance);
}

// Distance from p to triangle (a, b, c) (Ericson, Real-Time Collision Detection, 5.1.5).
double distance_to_triangle(const glm::dvec3& p, const glm::dvec3& a, const glm::dvec3& b,
                            const glm::dvec3& c) {
  const glm::dvec3 ab = b - a, ac = c - a, ap = p - a;
  const double d1 = glm::dot(ab, ap), d2 = glm::dot(ac, ap);
  if (d1 <= 0.0 && d2 <= 0.0) return glm::length(ap);
  const glm::dvec3 bp = p - b;
  const double d3 = glm::dot(ab, bp), d4 = glm::dot(ac, bp);
  if (d3 >= 0.0 && d4 <= d3) return glm::length(bp);
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0) return glm::length(ap - (d1 / (d1 - d3)) * ab);
  const glm::dvec3 cp = p - c;
  const double d5 = glm::dot(ab, cp), d6 = glm::dot(ac, cp);
  if (d6 >= 0.0 && d5 <= d6) return glm::length(cp);
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0) return glm::length(ap - (d2 / (d2 - d6)) * ac);
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0.0 && (d4 - d3) >= 0.0 && (d5 - d6) >= 0.0)
    return glm::length(bp - ((d4 - d3) / ((d4 - d3) + (d5 - d6))) * (c - b));
  const double denom = 1.0 / (va + vb + vc);
  return glm::length(ap - (vb * denom) * ab - (vc * denom) * ac);
}

// The clearance is what lets the walk skip ray tests, so it must never exceed the distance to
// the boundary mesh itself. Checked against that distance (brute force over every triangle) at
// random points inside the Duck, whose ears, beak and tail curve at a few voxels' radius, and
// reported for tightness near the surface (where the walk asks most).
TEST(DuckBoundary, ClearanceNeverExceedsTheDistanceToTheMesh) {
  UNSCATTER_SHARED_DATA(data);
  const PrinterProfile profile = testing::shipped_profile("j750");
  Diagnostics diagnostics;
  JobSettings settings = testing::direct_settings();
  settings.placement.size_mm = 6.0;
  const JobState job = prepare_job(load_mesh(data / "meshes/duck/Duck.glb", diagnostics), profile,
                                   settings, null_interrupter(), diagnostics);
  const Boundary boundary = Boundary(job.grid, profile.clear_coat_mm);
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  const glm::dvec3 lo = boundary.bounds_min(), size = boundary.bounds_max() - lo;
  std::vector<glm::dvec3> points;
  while (points.size() < 6000) {
    const glm::dvec3 p = lo + glm::dvec3(unit(rng), unit(rng), unit(rng)) * size;
    if (boundary.inside(p)) points.push_back(p);
  }
  std::vector<double> distance(points.size(), std::numeric_limits<double>::infinity());
  tbb::parallel_for(size_t(0), points.size(), [&](size_t i) {
    for (size_t t = 0; t < boundary.triangle_count(); ++t) {
      const auto v = boundary.triangle(t);
      distance[i] = std::min(distance[i], distance_to_triangle(points[i], v[0], v[1], v[2]));
    }
  });
  double slack = 0.0;
  int near = 0;
  for (size_t i = 0; i < points.size(); ++i) {
    const double clearance = boundary.clearance(points[i]);
    ASSERT_LE(clearance, distance[i])
        << "at " << points[i].x << " " << points[i].y << " " << points[i].z;
    if (distance[i] < 0.3) {
      slack += distance[i] - clearance;
      ++near;
    }
  }
  ASSERT_GT(near, 50);
  std::printf("[ info ] %zu points, %d within 0.3 mm: mean clearance %.4f mm below the distance\n",
              points.size(), near, slack / near);
}

TEST(Boundary, RefusesABandThatDoesNotReachPastTheCoat) {
  SolutionGrid grid;
  grid.voxel_mm = kVoxel;
  grid.exterior_band_mm = 0.1;
  grid.sdf = openvdb::FloatGrid::create(0.1f);
  EXPECT_THROW(Boundary(grid, 0.12), Error);
}

}  // namespace
}  // namespace unscatter
