// sample/builder.hpp — the specimen builder: packing, clump growth, bonding, measurement.
//
// Promise: build_specimen() returns a Specimen whose measured union porosity and bonded
// coordination number are within the tolerances of the targets, or throws InputError
// (before packing when a target is outside the documented bounds, during packing when the
// measured packing cannot reach it) saying which range the chosen clump mix reaches.
// Procedure (docs/specimen.md, "Specimen builder"): pack_grains() (dynamic, frictionless
// radius expansion to a small stress); with the auto clump mix, grains grow in place into
// clumps of overlapping equal spheres (each new member sphere offset into the free pore
// space, never overlapping another grain — cement overgrowth) until the porosity is
// reached; bonds between grain pairs whose closest spheres lie within the gap tolerance,
// the tolerance chosen as the gap of the (Z·N/2)-th closest pair; bond strength deviates
// drawn from the seed. Same options and seed → identical specimen.
#pragma once

#include <functional>
#include <string>

#include "arenite/model/material.hpp"
#include "arenite/sample/sample_config.hpp"
#include "arenite/sample/specimen.hpp"

namespace arenite::sample {

/// One line per call: stage, porosity, pressure, elapsed time.
using BuildProgress = std::function<void(const std::string& line)>;

Specimen build_specimen(const SampleOptions& options, const model::Material& material,
                        const BuildProgress& progress = {});

/// The human-readable report of a built specimen (counts, structure, clump mix, size
/// histogram, upscaling note, decisions).
std::string specimen_report(const Specimen& specimen);

}  // namespace arenite::sample
