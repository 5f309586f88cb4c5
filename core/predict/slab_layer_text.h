#pragma once
// The text form of a slab layer, ALBEDO:SIGMA_T:THICKNESS_MM[:G], where each of ALBEDO, SIGMA_T
// and G is one value or one per R, G, B channel (e.g. 0.99947:6,9,24:1.0). The slab command
// takes its --layer values in this form and the layered reference tables list their layers in
// it, so both are read by the same parser.
#include <string>
#include <vector>

#include "core/predict/slab.h"

namespace unscatter {

/// Parses "V" or "V1,V2,V3" into numbers; throws Error naming `what` on anything else (empty
/// fields, junk after a number, non-finite values).
std::vector<double> parse_channel_values(const std::string& text, const std::string& what);

/// Parses one --layer value "ALBEDO:SIGMA_T:THICKNESS_MM[:G]"; `default_g` stands in for a
/// missing G. Throws Error naming the layer text.
SlabLayer parse_slab_layer(const std::string& text, const std::vector<double>& default_g);

}  // namespace unscatter
