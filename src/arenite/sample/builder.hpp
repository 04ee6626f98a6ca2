// sample/builder.hpp — the specimen builder: packing, clump growth, bonding, measurement.
//
// Promise: build_specimen() returns a Specimen whose measured union porosity and bonded
// coordination number are within the tolerances of the targets, or throws InputError
// (before packing when a target is outside the documented bounds, during packing when the
// measured packing cannot reach it) saying which range the chosen clump mix reaches.
// Procedure (docs/specimen.md, "Specimen builder"): pack_grains() (rigid clumps jammed
// by FIRE energy minimisation: force-free, at rest); with the auto clump mix, cement
// overgrowth (sample/overgrowth.hpp: member spheres grown into the pores, never
// overlapping another grain) until the porosity is reached; mass properties of each
// union; bonds between grain pairs whose closest spheres lie within the gap tolerance,
// the tolerance chosen as the gap of the (Z·N/2)-th closest pair; bond strength
// deviates drawn from the seed. Same options and seed → identical specimen, whatever
// the thread count.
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
