#include "core/scene/winding_number.h"

#include <algorithm>
#include <cmath>
#include <glm/geometric.hpp>
#include <limits>
#include <numbers>

namespace unscatter {
namespace {

constexpr uint32_t kLeafTriangles = 8;

}  // namespace

double triangle_solid_angle(const glm::dvec3& p, const glm::dvec3& a, const glm::dvec3& b,
                            const glm::dvec3& c) {
  const glm::dvec3 x = a - p, y = b - p, z = c - p;
  const double lx = glm::length(x), ly = glm::length(y), lz = glm::length(z);
  const double numerator = glm::dot(x, glm::cross(y, z));
  if (numerator == 0.0) return 0.0;  // in the triangle's plane: the principal value
  const double denominator =
      lx * ly * lz + glm::dot(x, y) * lz + glm::dot(y, z) * lx + glm::dot(z, x) * ly;
  return 2.0 * std::atan2(numerator, denominator);
}

WindingNumber::WindingNumber(const std::vector<glm::vec3>& points,
                             const std::vector<glm::uvec3>& triangles, double beta)
    : beta_(beta) {
  const size_t n = triangles.size();
  a_.resize(n);
  b_.resize(n);
  c_.resize(n);
  order_.resize(n);
  for (size_t t = 0; t < n; ++t) {
    a_[t] = glm::dvec3(points[triangles[t].x]);
    b_[t] = glm::dvec3(points[triangles[t].y]);
    c_[t] = glm::dvec3(points[triangles[t].z]);
    order_[t] = uint32_t(t);
  }
  if (n > 0) {
    nodes_.reserve(2 * n / kLeafTriangles + 2);
    build(0, uint32_t(n));
  }
  // Corners in tree order, so that a leaf's triangles are contiguous.
  std::vector<glm::dvec3> a(n), b(n), c(n);
  for (size_t i = 0; i < n; ++i) {
    a[i] = a_[order_[i]];
    b[i] = b_[order_[i]];
    c[i] = c_[order_[i]];
  }
  a_.swap(a);
  b_.swap(b);
  c_.swap(c);
}

int32_t WindingNumber::build(uint32_t begin, uint32_t end) {
  const int32_t index = int32_t(nodes_.size());
  nodes_.emplace_back();
  Node node;
  node.begin = begin;
  node.end = end;
  double area = 0.0;
  glm::dvec3 lo(std::numeric_limits<double>::max()), hi(-std::numeric_limits<double>::max());
  glm::dvec3 weighted(0.0), centroid_sum(0.0);
  for (uint32_t i = begin; i < end; ++i) {
    const uint32_t t = order_[i];
    const glm::dvec3 normal = 0.5 * glm::cross(b_[t] - a_[t], c_[t] - a_[t]);
    const double triangle_area = glm::length(normal);
    const glm::dvec3 centroid = (a_[t] + b_[t] + c_[t]) / 3.0;
    node.vector_area += normal;
    weighted += triangle_area * centroid;
    centroid_sum += centroid;
    area += triangle_area;
    lo = glm::min(lo, centroid);
    hi = glm::max(hi, centroid);
  }
  node.centre = area > 0.0 ? weighted / area : centroid_sum / double(end - begin);
  for (uint32_t i = begin; i < end; ++i) {
    const uint32_t t = order_[i];
    node.radius = std::max({node.radius, glm::length(a_[t] - node.centre),
                            glm::length(b_[t] - node.centre), glm::length(c_[t] - node.centre)});
  }
  if (end - begin > kLeafTriangles) {
    const glm::dvec3 extent = hi - lo;
    const int axis =
        extent.x >= extent.y && extent.x >= extent.z ? 0 : (extent.y >= extent.z ? 1 : 2);
    const uint32_t middle = begin + (end - begin) / 2;
    // Median split on the longest axis of the centroids; ties broken by index, so the tree
    // (and every sum) is the same on every run.
    std::nth_element(order_.begin() + begin, order_.begin() + middle, order_.begin() + end,
                     [&](uint32_t p, uint32_t q) {
                       const double cp = a_[p][axis] + b_[p][axis] + c_[p][axis];
                       const double cq = a_[q][axis] + b_[q][axis] + c_[q][axis];
                       return cp != cq ? cp < cq : p < q;
                     });
    node.left = build(begin, middle);
    node.right = build(middle, end);
  }
  nodes_[size_t(index)] = node;
  return index;
}

double WindingNumber::operator()(const glm::dvec3& p) const {
  if (nodes_.empty()) return 0.0;
  double solid_angle = 0.0;
  int32_t stack[128];
  int depth = 0;
  stack[depth++] = 0;
  while (depth > 0) {
    const Node& node = nodes_[size_t(stack[--depth])];
    const glm::dvec3 to_centre = node.centre - p;
    const double distance = glm::length(to_centre);
    if (distance > beta_ * node.radius) {
      // Dipole: the cluster's vector area seen from p. (The next order, the vector area's first
      // moment, converges faster far away but was measured worse at beta 2-3 than this alone.)
      solid_angle += glm::dot(node.vector_area, to_centre) / (distance * distance * distance);
      continue;
    }
    if (node.left < 0) {
      for (uint32_t i = node.begin; i < node.end; ++i)
        solid_angle += triangle_solid_angle(p, a_[i], b_[i], c_[i]);
      continue;
    }
    stack[depth++] = node.right;
    stack[depth++] = node.left;
  }
  return solid_angle / (4.0 * std::numbers::pi);
}

double WindingNumber::across(const glm::dvec3& a, const glm::dvec3& b, const glm::dvec3& c) const {
  const glm::dvec3 normal = glm::cross(b - a, c - a);
  const double length = glm::length(normal);
  const glm::dvec3 centroid = (a + b + c) / 3.0;
  if (!(length > 0.0)) return (*this)(centroid);
  const double edge = std::max({glm::length(b - a), glm::length(c - b), glm::length(a - c)});
  const glm::dvec3 offset = (1e-3 * edge / length) * normal;
  return 0.5 * ((*this)(centroid + offset) + (*this)(centroid - offset));
}

double WindingNumber::exact(const glm::dvec3& p) const {
  double solid_angle = 0.0;
  for (size_t i = 0; i < a_.size(); ++i)
    solid_angle += triangle_solid_angle(p, a_[i], b_[i], c_[i]);
  return solid_angle / (4.0 * std::numbers::pi);
}

}  // namespace unscatter
