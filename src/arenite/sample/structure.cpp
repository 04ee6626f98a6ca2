// sample/structure.cpp — porosity by exact line integration on a stratified line grid,
// contacts by a cell list, histograms. Formulas and error analysis: docs/specimen.md.
#include "arenite/sample/structure.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <numeric>
#include <sstream>
#include <stdexcept>
#include <string>
#include <utility>

namespace arenite::sample {
namespace {

void validate_spheres(const char* who, const std::vector<Eigen::Vector3d>& centres,
                      const std::vector<double>& radii) {
  if (centres.size() != radii.size()) {
    std::ostringstream os;
    os << who << ": " << centres.size() << " centres but " << radii.size() << " radii";
    throw std::invalid_argument(os.str());
  }
  for (std::size_t i = 0; i < radii.size(); ++i) {
    if (!std::isfinite(radii[i]) || radii[i] <= 0.0) {
      std::ostringstream os;
      os << who << ": radius of sphere " << i << " = " << radii[i]
         << " must be finite and > 0 (metres)";
      throw std::invalid_argument(os.str());
    }
    if (!centres[i].allFinite()) {
      std::ostringstream os;
      os << who << ": centre of sphere " << i << " is not finite";
      throw std::invalid_argument(os.str());
    }
  }
}

// splitmix64: a stateless hash giving each stratum its own jitter, independent of the
// order in which strata are visited.
std::uint64_t mix(std::uint64_t x) {
  x += 0x9e3779b97f4a7c15ULL;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
  return x ^ (x >> 31);
}

double unit_double(std::uint64_t bits) {
  return static_cast<double>(bits >> 11) * 0x1.0p-53;
}

}  // namespace

PorosityMeasurement measure_porosity(const SpecimenGeometry& specimen,
                                     const std::vector<Eigen::Vector3d>& centres,
                                     const std::vector<double>& radii,
                                     const PorosityOptions& options) {
  validate_spheres("measure_porosity", centres, radii);
  PorosityMeasurement m;
  m.specimen_volume_m3 = specimen.volume_m3();
  const AxisAlignedBox box = specimen.bounding_box();
  const double y0 = box.lo.y(), z0 = box.lo.z();
  const double ly = box.hi.y() - y0, lz = box.hi.z() - z0;

  double spacing = options.line_spacing_m;
  double r_mean = 0.0, r_max = 0.0;
  for (double r : radii) {
    r_mean += r;
    r_max = std::max(r_max, r);
  }
  if (!radii.empty()) r_mean /= static_cast<double>(radii.size());
  if (!std::isfinite(spacing) || spacing < 0.0) {
    throw std::invalid_argument("measure_porosity: line_spacing_m must be finite and >= 0");
  }
  if (spacing == 0.0) {
    if (!std::isfinite(options.lines_per_mean_radius) || options.lines_per_mean_radius <= 0.0) {
      throw std::invalid_argument("measure_porosity: lines_per_mean_radius must be > 0");
    }
    spacing = radii.empty() ? std::min(ly, lz) / 64.0 : r_mean / options.lines_per_mean_radius;
  }
  // Strata: an even number along y so that neighbouring pairs (2k, 2k+1) tile each row.
  const double ny_d = 2.0 * std::ceil(ly / (2.0 * spacing));
  const double nz_d = std::max(1.0, std::ceil(lz / spacing));
  if (ny_d * nz_d > static_cast<double>(options.max_lines)) {
    std::ostringstream os;
    os << "measure_porosity: " << ny_d * nz_d << " lines needed at spacing " << spacing
       << " m exceed max_lines = " << options.max_lines << "; use a larger line spacing";
    throw std::invalid_argument(os.str());
  }
  const std::size_t ny = static_cast<std::size_t>(ny_d), nz = static_cast<std::size_t>(nz_d);
  const double sy = ly / static_cast<double>(ny), sz = lz / static_cast<double>(nz);
  m.lines = ny * nz;
  m.line_spacing_y_m = sy;
  m.line_spacing_z_m = sz;

  // Blocks of gb × gb strata share one candidate list (gb even, block edge ≈ mean radius).
  const std::size_t gb =
      2 * static_cast<std::size_t>(std::max(1.0, std::round(r_mean / (2.0 * spacing))));
  const std::size_t nby = (ny + gb - 1) / gb, nbz = (nz + gb - 1) / gb;
  const double by = sy * static_cast<double>(gb), bz = sz * static_cast<double>(gb);

  // Spheres in order of their leftmost x, so each block's chord list comes nearly sorted.
  std::vector<std::uint32_t> order;
  order.reserve(radii.size());
  for (std::size_t i = 0; i < radii.size(); ++i) {
    const auto& c = centres[i];
    const double r = radii[i];
    if (c.x() + r < box.lo.x() || c.x() - r > box.hi.x() || c.y() + r < box.lo.y() ||
        c.y() - r > box.hi.y() || c.z() + r < box.lo.z() || c.z() - r > box.hi.z()) {
      continue;  // cannot meet the specimen
    }
    order.push_back(static_cast<std::uint32_t>(i));
  }
  std::sort(order.begin(), order.end(), [&](std::uint32_t a, std::uint32_t b) {
    return centres[a].x() - radii[a] < centres[b].x() - radii[b];
  });
  std::vector<double> cx(order.size()), cy(order.size()), cz(order.size()), r2(order.size());
  for (std::size_t k = 0; k < order.size(); ++k) {
    cx[k] = centres[order[k]].x();
    cy[k] = centres[order[k]].y();
    cz[k] = centres[order[k]].z();
    r2[k] = radii[order[k]] * radii[order[k]];
  }
  auto block_range = [](double lo_coord, double hi_coord, double origin, double edge,
                        std::size_t n) {
    const double a = std::floor((lo_coord - origin) / edge);
    const double b = std::floor((hi_coord - origin) / edge);
    const auto clamp = [n](double v) {
      return static_cast<std::size_t>(std::clamp(v, 0.0, static_cast<double>(n - 1)));
    };
    return std::pair{clamp(a), clamp(b)};
  };
  // Candidate lists per block (CSR): every sphere whose (y, z) square meets the block.
  std::vector<std::size_t> start(nby * nbz + 1, 0);
  auto for_each_block_of = [&](std::size_t k, auto&& visit) {
    const double r = std::sqrt(r2[k]);
    const auto [iy0, iy1] = block_range(cy[k] - r, cy[k] + r, y0, by, nby);
    const auto [iz0, iz1] = block_range(cz[k] - r, cz[k] + r, z0, bz, nbz);
    for (std::size_t iz = iz0; iz <= iz1; ++iz) {
      for (std::size_t iy = iy0; iy <= iy1; ++iy) visit(iz * nby + iy);
    }
  };
  for (std::size_t k = 0; k < order.size(); ++k) {
    for_each_block_of(k, [&](std::size_t b) { ++start[b + 1]; });
  }
  std::partial_sum(start.begin(), start.end(), start.begin());
  std::vector<std::uint32_t> members(start.back());
  {
    std::vector<std::size_t> fill(start.begin(), start.end() - 1);
    for (std::size_t k = 0; k < order.size(); ++k) {
      for_each_block_of(k,
                        [&](std::size_t b) { members[fill[b]++] = static_cast<std::uint32_t>(k); });
    }
  }

  // Solid length along the line of stratum (iy, iz), jittered inside the stratum.
  std::vector<Interval> spec, chords;
  auto solid_length = [&](std::size_t iy, std::size_t iz, std::size_t first, std::size_t last) {
    const std::uint64_t h = mix(options.seed ^ mix(iy * 0x100000001b3ULL + iz));
    const double y = y0 + (static_cast<double>(iy) + unit_double(h)) * sy;
    const double z = z0 + (static_cast<double>(iz) + unit_double(mix(h))) * sz;
    specimen.chord_along_x(y, z, spec);
    if (spec.empty()) return 0.0;
    const double xlo = spec.front().first, xhi = spec.back().second;
    chords.clear();
    for (std::size_t q = first; q < last; ++q) {
      const std::uint32_t k = members[q];
      const double dy = y - cy[k], dz = z - cz[k];
      const double rho2 = dy * dy + dz * dz;
      if (rho2 >= r2[k]) continue;
      const double half = std::sqrt(r2[k] - rho2);
      const double a = cx[k] - half, e = cx[k] + half;
      if (e <= xlo || a >= xhi) continue;
      chords.emplace_back(a, e);
      // Insertion step: the list arrives nearly sorted.
      for (std::size_t t = chords.size() - 1; t > 0 && chords[t].first < chords[t - 1].first; --t) {
        std::swap(chords[t], chords[t - 1]);
      }
    }
    double length = 0.0;
    std::size_t t = 0;
    while (t < chords.size()) {  // merge overlapping chords, clip by the specimen
      const double a = chords[t].first;
      double e = chords[t].second;
      for (++t; t < chords.size() && chords[t].first <= e; ++t) e = std::max(e, chords[t].second);
      for (const auto& [p, q] : spec) length += std::max(0.0, std::min(e, q) - std::max(a, p));
    }
    return length;
  };

  double sum = 0.0, var = 0.0;
  for (std::size_t bzi = 0; bzi < nbz; ++bzi) {
    for (std::size_t byi = 0; byi < nby; ++byi) {
      const std::size_t b = bzi * nby + byi;
      const std::size_t iy_end = std::min(ny, (byi + 1) * gb);
      const std::size_t iz_end = std::min(nz, (bzi + 1) * gb);
      for (std::size_t iz = bzi * gb; iz < iz_end; ++iz) {
        for (std::size_t iy = byi * gb; iy < iy_end; iy += 2) {
          const double l1 = solid_length(iy, iz, start[b], start[b + 1]);
          const double l2 = solid_length(iy + 1, iz, start[b], start[b + 1]);
          sum += l1 + l2;
          var += (l1 - l2) * (l1 - l2);  // collapsed strata: E[(y1 − y2)²] ≥ Var(y1 + y2)
        }
      }
    }
  }
  const double area = sy * sz;
  m.solid_volume_m3 = area * sum;
  m.porosity = 1.0 - m.solid_volume_m3 / m.specimen_volume_m3;
  m.standard_error = area * std::sqrt(var) / m.specimen_volume_m3;
  return m;
}

ContactCount find_contacts(const std::vector<Eigen::Vector3d>& centres,
                           const std::vector<double>& radii,
                           const std::vector<std::size_t>& grain_of_sphere,
                           double gap_tolerance_m) {
  validate_spheres("find_contacts", centres, radii);
  if (!std::isfinite(gap_tolerance_m) || gap_tolerance_m < 0.0) {
    throw std::invalid_argument("find_contacts: gap_tolerance_m must be finite and >= 0");
  }
  const std::size_t n = radii.size();
  std::vector<std::size_t> grain = grain_of_sphere;
  if (grain.empty()) {
    grain.resize(n);
    std::iota(grain.begin(), grain.end(), std::size_t{0});
  } else if (grain.size() != n) {
    std::ostringstream os;
    os << "find_contacts: grain_of_sphere has " << grain.size() << " entries for " << n
       << " spheres";
    throw std::invalid_argument(os.str());
  }
  ContactCount out;
  out.grains = n == 0 ? 0 : *std::max_element(grain.begin(), grain.end()) + 1;
  out.contacts_per_grain.assign(out.grains, 0);
  if (n == 0) return out;

  // Cell list: edge ≥ the largest contact reach, so neighbours lie in the 27 cells around.
  Eigen::Vector3d lo = centres[0], hi = centres[0];
  double r_max = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    lo = lo.cwiseMin(centres[i]);
    hi = hi.cwiseMax(centres[i]);
    r_max = std::max(r_max, radii[i]);
  }
  double edge = 2.0 * r_max + gap_tolerance_m;
  auto cells_along = [&](int k) {
    return static_cast<std::size_t>(std::floor((hi[k] - lo[k]) / edge)) + 1;
  };
  // A sparse cloud would make too many empty cells: coarsen to at most ~4 cells a sphere.
  while (static_cast<double>(cells_along(0)) * static_cast<double>(cells_along(1)) *
             static_cast<double>(cells_along(2)) >
         4.0 * static_cast<double>(n) + 64.0) {
    edge *= 1.5;
  }
  const std::size_t nx = cells_along(0), ny = cells_along(1), nz = cells_along(2);
  auto cell_of = [&](const Eigen::Vector3d& c) {
    const auto ix = std::min(nx - 1, static_cast<std::size_t>((c.x() - lo.x()) / edge));
    const auto iy = std::min(ny - 1, static_cast<std::size_t>((c.y() - lo.y()) / edge));
    const auto iz = std::min(nz - 1, static_cast<std::size_t>((c.z() - lo.z()) / edge));
    return std::array<std::size_t, 3>{ix, iy, iz};
  };
  std::vector<std::size_t> start(nx * ny * nz + 1, 0), cell(n);
  for (std::size_t i = 0; i < n; ++i) {
    const auto c = cell_of(centres[i]);
    cell[i] = (c[2] * ny + c[1]) * nx + c[0];
    ++start[cell[i] + 1];
  }
  std::partial_sum(start.begin(), start.end(), start.begin());
  std::vector<std::size_t> sorted(n), fill(start.begin(), start.end() - 1);
  for (std::size_t i = 0; i < n; ++i) sorted[fill[cell[i]]++] = i;

  for (std::size_t i = 0; i < n; ++i) {
    const auto c = cell_of(centres[i]);
    for (std::size_t dz = 0; dz < 3; ++dz) {
      if (c[2] + dz < 1 || c[2] + dz > nz) continue;
      for (std::size_t dy = 0; dy < 3; ++dy) {
        if (c[1] + dy < 1 || c[1] + dy > ny) continue;
        for (std::size_t dx = 0; dx < 3; ++dx) {
          if (c[0] + dx < 1 || c[0] + dx > nx) continue;
          const std::size_t b = ((c[2] + dz - 1) * ny + (c[1] + dy - 1)) * nx + (c[0] + dx - 1);
          for (std::size_t q = start[b]; q < start[b + 1]; ++q) {
            const std::size_t j = sorted[q];
            if (j <= i || grain[j] == grain[i]) continue;
            const double reach = radii[i] + radii[j] + gap_tolerance_m;
            const double d2 = (centres[i] - centres[j]).squaredNorm();
            if (d2 <= reach * reach) {
              out.sphere_contacts.push_back({i, j, std::sqrt(d2) - radii[i] - radii[j]});
            }
          }
        }
      }
    }
  }
  std::sort(out.sphere_contacts.begin(), out.sphere_contacts.end(),
            [](const SphereContact& x, const SphereContact& y) {
              return x.a != y.a ? x.a < y.a : x.b < y.b;
            });
  std::vector<std::pair<std::size_t, std::size_t>> pairs;
  pairs.reserve(out.sphere_contacts.size());
  for (const auto& sc : out.sphere_contacts) {
    pairs.emplace_back(std::min(grain[sc.a], grain[sc.b]), std::max(grain[sc.a], grain[sc.b]));
  }
  std::sort(pairs.begin(), pairs.end());
  pairs.erase(std::unique(pairs.begin(), pairs.end()), pairs.end());
  out.grain_contacts = pairs.size();
  for (const auto& [g, h] : pairs) {
    ++out.contacts_per_grain[g];
    ++out.contacts_per_grain[h];
  }
  return out;
}

double coordination_number(std::size_t bonds, std::size_t grains) {
  if (grains == 0) throw std::invalid_argument("coordination_number: no grains");
  return 2.0 * static_cast<double>(bonds) / static_cast<double>(grains);
}

double coordination_number(const ContactCount& contacts) {
  return coordination_number(contacts.grain_contacts, contacts.grains);
}

double mean_coordination_number(const ContactCount& contacts,
                                const std::vector<std::size_t>& selected_grains) {
  if (selected_grains.empty()) {
    throw std::invalid_argument("mean_coordination_number: no grains selected");
  }
  double sum = 0.0;
  for (std::size_t g : selected_grains) {
    if (g >= contacts.contacts_per_grain.size()) {
      throw std::invalid_argument("mean_coordination_number: grain index " + std::to_string(g) +
                                  " out of range");
    }
    sum += static_cast<double>(contacts.contacts_per_grain[g]);
  }
  return sum / static_cast<double>(selected_grains.size());
}

std::size_t Histogram::total() const {
  return std::accumulate(counts.begin(), counts.end(), below + above);
}

Histogram histogram(const std::vector<double>& values, std::size_t bins, double lo, double hi) {
  if (bins == 0) throw std::invalid_argument("histogram: bins must be >= 1");
  if (!std::isfinite(lo) || !std::isfinite(hi) || !(lo < hi)) {
    throw std::invalid_argument("histogram: the range needs finite lo < hi");
  }
  Histogram h;
  h.edges.resize(bins + 1);
  const double width = (hi - lo) / static_cast<double>(bins);
  for (std::size_t k = 0; k <= bins; ++k) {
    h.edges[k] = lo + (hi - lo) * (static_cast<double>(k) / static_cast<double>(bins));
  }
  h.edges.back() = hi;
  h.counts.assign(bins, 0);
  for (double v : values) {
    if (!std::isfinite(v)) throw std::invalid_argument("histogram: non-finite value");
    if (v < lo) {
      ++h.below;
      continue;
    }
    if (v > hi) {
      ++h.above;
      continue;
    }
    auto k = std::min(bins - 1, static_cast<std::size_t>((v - lo) / width));
    while (k > 0 && v < h.edges[k]) --k;
    while (k + 1 < bins && v >= h.edges[k + 1]) ++k;
    ++h.counts[k];
  }
  return h;
}

Histogram grain_size_histogram(const std::vector<double>& radii, std::size_t bins) {
  if (radii.empty()) throw std::invalid_argument("grain_size_histogram: no radii");
  const auto [mn, mx] = std::minmax_element(radii.begin(), radii.end());
  double lo = *mn, hi = *mx;
  if (!(lo < hi)) {
    lo *= 1.0 - 1e-9;
    hi *= 1.0 + 1e-9;
  }
  return histogram(radii, bins, lo, hi);
}

}  // namespace arenite::sample
