#include "core/refine/algorithm1.h"

#include <algorithm>
#include <cmath>
#include <glm/common.hpp>

#include "core/common/error.h"

namespace unscatter {
namespace {

glm::dvec3 clamp01(const glm::dvec3& v) {
  return glm::clamp(v, 0.0, 1.0);
}

// The per-sample residual carried from layer to layer: each layer's voxels read `carried`, write
// their candidates into `sum`/`count`, and the layer's means replace `carried` at its end.
class LayerCarry {
 public:
  explicit LayerCarry(std::vector<glm::dvec3> initial)
      : carried_(std::move(initial)),
        sum_(carried_.size(), glm::dvec3(0.0)),
        count_(carried_.size(), 0) {}
  const glm::dvec3& carried(int32_t s) const { return carried_[size_t(s)]; }
  std::vector<glm::dvec3> take() { return std::move(carried_); }
  void pass_on(int32_t s, const glm::dvec3& value) {
    if (count_[size_t(s)]++ == 0) touched_.push_back(s);
    sum_[size_t(s)] += value;
  }
  void end_layer() {
    for (int32_t s : touched_) {
      carried_[size_t(s)] = sum_[size_t(s)] / double(count_[size_t(s)]);
      sum_[size_t(s)] = glm::dvec3(0.0);
      count_[size_t(s)] = 0;
    }
    touched_.clear();
  }

 private:
  std::vector<glm::dvec3> carried_, sum_;
  std::vector<uint32_t> count_;
  std::vector<int32_t> touched_;
};

// Lighten(D+, c): from the deepest iso-layer up to the surface; `sample_of(i)` is voxel i's
// c-th correspondence (-1: none) and `depth_of(i)` its distance to that sample's surface, below
// which the compression stops. `influence_of(i)` = w in (0, 1]: the voxel takes w times the
// residual, which settles all of it; only what the voxel had no room for travels on. Returns
// what the sample's voxels could not take.
template <typename SampleOf, typename DepthOf, typename InfluenceOf>
std::vector<glm::dvec3> lighten(const Correspondences& k, const std::vector<glm::dvec3>& positive,
                                const RefineParameters& parameters, SampleOf sample_of,
                                DepthOf depth_of, InfluenceOf influence_of,
                                SolutionValues& values) {
  LayerCarry carry(positive);
  // What the voxels of each sample's last layer could not take: the excess the further sides
  // get. Near the surface the carry passes everything on (so every shallow layer lightens), but
  // what those layers took is spent, or a thin wall would lighten its other side by the whole
  // residual again.
  LayerCarry excess(positive);
  for (int z = k.layers() - 1; z >= 0; --z) {
    for (size_t i = k.layer_begin[size_t(z)]; i < k.layer_begin[size_t(z) + 1]; ++i) {
      const int32_t s = sample_of(i);
      if (s < 0) continue;
      const glm::dvec3 d = carry.carried(s);
      const double w = influence_of(i);
      if (w >= 1.0) {  // every primary pass: the paper's update, to the bit
        const glm::dvec3 v = glm::dvec3(values[i]) + d;
        // Compression: what a voxel cannot take travels on; near the surface all of it does.
        carry.pass_on(s, depth_of(i) >= parameters.compression_stop_mm ? clamp01(v - 1.0) : d);
        excess.pass_on(s, clamp01(v - 1.0));
        values[i] = glm::vec3(clamp01(v));
        continue;
      }
      const glm::dvec3 before(values[i]);
      const glm::dvec3 taken = glm::min(w * d, 1.0 - before);
      const glm::dvec3 left = glm::max(d - taken / w, 0.0);
      carry.pass_on(s, depth_of(i) >= parameters.compression_stop_mm ? left : d);
      excess.pass_on(s, left);
      values[i] = glm::vec3(clamp01(before + taken));
    }
    carry.end_layer();
    excess.end_layer();
  }
  return excess.take();
}

// Darken(D-): from the surface down along the nearest correspondences. A voxel that stands in
// for samples owning none of its layer darkens by the mean of its owner's and their residuals,
// and what it cannot take travels on for each of them.
void darken(const Correspondences& k, const std::vector<glm::dvec3>& negative,
            const RefineParameters& parameters, const LayerStandIns* stand_ins,
            SolutionValues& values) {
  LayerCarry carry(negative);
  std::vector<glm::dvec3> shared, overflow;  // per voxel of the layer
  std::vector<uint32_t> sharing;
  for (int z = 0; z < k.layers(); ++z) {
    const size_t begin = k.layer_begin[size_t(z)], end = k.layer_begin[size_t(z) + 1];
    // The layer's stand-ins.
    const size_t first = stand_ins ? stand_ins->layer_begin[size_t(z)] : 0;
    const size_t last = stand_ins ? stand_ins->layer_begin[size_t(z) + 1] : 0;
    if (first < last) {
      shared.assign(end - begin, glm::dvec3(0.0));
      sharing.assign(end - begin, 0);
      overflow.assign(end - begin, glm::dvec3(0.0));
      for (size_t j = first; j < last; ++j) {
        shared[stand_ins->voxel[j] - begin] += carry.carried(stand_ins->sample[j]);
        ++sharing[stand_ins->voxel[j] - begin];
      }
    }
    for (size_t i = begin; i < end; ++i) {
      const int32_t s = k.nearest[i];
      glm::dvec3 d = carry.carried(s);
      if (first < last && sharing[i - begin] > 0)
        d = (d + shared[i - begin]) / double(1 + sharing[i - begin]);
      const glm::dvec3 v = glm::dvec3(values[i]) + parameters.c_p * d;
      const glm::dvec3 over = glm::clamp(parameters.c_a * v, -2.0, 0.0);
      carry.pass_on(s, over);
      if (first < last) overflow[i - begin] = over;
      values[i] = glm::vec3(clamp01(v));
    }
    for (size_t j = first; j < last; ++j)
      carry.pass_on(stand_ins->sample[j], overflow[stand_ins->voxel[j] - begin]);
    carry.end_layer();
  }
}

}  // namespace

double negotiation_influence(const RefineParameters& parameters, double distance_mm) {
  if (!(parameters.negotiation_length_mm > 0.0)) return 1.0;
  return std::min(1.0, std::exp(-distance_mm / parameters.negotiation_length_mm));
}

void refine_solution(const Correspondences& correspondences,
                     const std::vector<glm::dvec3>& residual, const RefineParameters& parameters,
                     SolutionValues& values, const LayerStandIns* stand_ins) {
  if (values.size() != correspondences.size())
    throw Error("refine: solution and correspondences differ in size");
  if (stand_ins && stand_ins->layer_begin.size() != size_t(correspondences.layers()) + 1)
    throw Error("refine: stand-in voxels and correspondences differ in layers");
  std::vector<glm::dvec3> positive(residual.size()), negative(residual.size());
  for (size_t s = 0; s < residual.size(); ++s) {
    positive[s] = glm::max(residual[s], 0.0);
    negative[s] = glm::min(residual[s], 0.0);
  }
  const Correspondences& k = correspondences;
  positive = lighten(
      k, positive, parameters, [&](size_t i) { return k.nearest[i]; },
      [&](size_t i) { return double(k.depth_mm[i]); }, [](size_t) { return 1.0; }, values);
  darken(k, negative, parameters, stand_ins, values);
  // The secondary passes of thin parts (§5.2): what a side could not lighten on its own goes
  // into the voxels of the other sides nearest to it first. "Near the surface" is near the
  // further sample's side: a thin wall's voxels all lie within 0.25 mm of their nearest face.
  if (k.further.size() == k.size() && k.further_mm.size() == k.size())
    for (int c = 0; c < Correspondences::kFurther; ++c)
      positive = lighten(
          k, positive, parameters, [&](size_t i) { return k.further[i][size_t(c)]; },
          [&](size_t i) { return double(k.further_mm[i][size_t(c)]); },
          [&](size_t i) { return negotiation_influence(parameters, k.further_mm[i][size_t(c)]); },
          values);
}

}  // namespace unscatter
