// lab_tests/skeleton_check.hpp — the uncemented-skeleton check of a specimen: what its grains
// carry without cement (docs/lab-tests.md, "The uncemented skeleton").
//
// Promise: check_skeleton() builds a proxy of the specimen — the same builder options and
// seed with `proxy_grains` grains in the paper's 38 × 90 mm cylinder (or the specimen's own
// cylinder) — runs the triaxial test with `skeleton = true` on it (consolidation to σ3,
// every bond removed, consolidation again, axial loading to a peak and past it) and returns
// the mobilised friction angle φ = asin((σ1/σ3 − 1)/(σ1/σ3 + 1)) at the peak and at the end.
// A sand-like skeleton mobilises 30–42° and softens; above kSkeletonWarningDeg the grains
// interlock, and the specimen's strengths include that. Deterministic (same options, same
// result on any thread count). Nothing is written.
#pragma once

#include "arenite/model/material.hpp"
#include "arenite/sample/sample_config.hpp"
#include "arenite/sample/specimen.hpp"

namespace arenite::lab_tests {

/// Above this peak angle `arenite sample` warns that the grains interlock.
inline constexpr double kSkeletonWarningDeg = 45.0;

struct SkeletonCheckOptions {
  std::size_t proxy_grains = 400;
  double confining_pressure_pa = 20e6;
  int threads = 1;
};

sample::SkeletonCheck check_skeleton(const sample::SampleOptions& specimen_options,
                                     const model::Material& material,
                                     const SkeletonCheckOptions& options = {});

}  // namespace arenite::lab_tests
