#include "core/color/colorchecker.h"

#include <cstdio>

namespace unscatter {

const std::array<ColorCheckerPatch, 24>& colorchecker_patches() {
  // Must equal ../shared/data/reference/colorchecker_srgb.tsv (chart_model_test checks).
  static const std::array<ColorCheckerPatch, 24> patches = {{
      {1, "dark skin", {116, 79, 65}},        // #744F41
      {2, "light skin", {197, 144, 127}},     // #C5907F
      {3, "blue sky", {91, 120, 155}},        // #5B789B
      {4, "foliage", {91, 108, 64}},          // #5B6C40
      {5, "blue flower", {131, 127, 175}},    // #837FAF
      {6, "bluish green", {95, 189, 172}},    // #5FBDAC
      {7, "orange", {224, 124, 48}},          // #E07C30
      {8, "purplish blue", {69, 90, 167}},    // #455AA7
      {9, "moderate red", {197, 80, 95}},     // #C5505F
      {10, "purple", {93, 58, 104}},          // #5D3A68
      {11, "yellow green", {156, 187, 58}},   // #9CBB3A
      {12, "orange yellow", {227, 161, 39}},  // #E3A127
      {13, "blue", {40, 62, 145}},            // #283E91
      {14, "green", {61, 147, 70}},           // #3D9346
      {15, "red", {178, 54, 57}},             // #B23639
      {16, "yellow", {236, 199, 15}},         // #ECC70F
      {17, "magenta", {191, 79, 146}},        // #BF4F92
      {18, "cyan", {0, 133, 165}},            // #0085A5
      {19, "white 9.5", {241, 242, 235}},     // #F1F2EB
      {20, "neutral 8", {201, 202, 201}},     // #C9CAC9
      {21, "neutral 6.5", {161, 163, 163}},   // #A1A3A3
      {22, "neutral 5", {121, 121, 121}},     // #797979
      {23, "neutral 3.5", {83, 84, 85}},      // #535455
      {24, "black 2", {50, 50, 50}},          // #323232
  }};
  return patches;
}

std::string colorchecker_name(const ColorCheckerPatch& patch) {
  char text[64];
  std::snprintf(text, sizeof text, "colorchecker %02d %s", patch.index, patch.name);
  return text;
}

}  // namespace unscatter
