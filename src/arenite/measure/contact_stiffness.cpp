// measure/contact_stiffness.cpp — see contact_stiffness.hpp.
#include "arenite/measure/contact_stiffness.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <tuple>

namespace arenite::measure {

namespace {

auto key(const PairForce& p) {
  return std::tie(p.grain_a, p.sphere_a, p.grain_b, p.sphere_b);
}

}  // namespace

void advance_orientations(const engine::Simulation& sim, std::vector<Quat>& orientation_by_id,
                          const std::vector<std::uint8_t>& tracked_by_id) {
  const auto& ids = sim.grain_ids();
  const double dt = sim.timestep();
  for (std::size_t g = 0; g < sim.grain_count(); ++g) {
    if (sim.grain_sphere_count(g) != 1) continue;
    const auto id = ids[g];
    if (!tracked_by_id.empty() && (id >= tracked_by_id.size() || !tracked_by_id[id])) continue;
    if (id >= orientation_by_id.size()) orientation_by_id.resize(id + 1, Quat::Identity());
    const Vec3 w = sim.grain_angular_velocities()[g] * dt;
    const double angle = w.norm();
    if (angle > 0)
      orientation_by_id[id] =
          (Quat(Eigen::AngleAxisd(angle, w / angle)) * orientation_by_id[id]).normalized();
  }
}

PairSnapshot capture_pairs(const engine::Simulation& sim,
                           const std::vector<std::uint8_t>& of_interest_by_id,
                           const std::vector<Quat>& single_sphere_orientation_by_id) {
  PairSnapshot s;
  const auto& ids = sim.grain_ids();
  std::uint32_t max_id = 0;
  for (const auto id : ids) max_id = std::max(max_id, id);
  s.position_by_id.assign(sim.grain_count() ? max_id + 1 : 0, Vec3::Zero());
  s.orientation_by_id.assign(s.position_by_id.size(), Quat::Identity());
  for (std::size_t g = 0; g < sim.grain_count(); ++g) {
    s.position_by_id[ids[g]] = sim.grain_positions()[g];
    s.orientation_by_id[ids[g]] = sim.grain_orientations()[g];
    if (sim.grain_sphere_count(g) == 1 && ids[g] < single_sphere_orientation_by_id.size())
      s.orientation_by_id[ids[g]] = single_sphere_orientation_by_id[ids[g]];
  }
  const auto& sg = sim.sphere_grains();
  auto wanted = [&](std::uint32_t ga, std::uint32_t gb) {
    if (of_interest_by_id.empty()) return true;
    auto f = [&](std::uint32_t g) {
      const auto id = ids[g];
      return id < of_interest_by_id.size() && of_interest_by_id[id] != 0;
    };
    return f(ga) || f(gb);
  };
  auto make = [&](std::uint32_t a, std::uint32_t b, const Vec3& point, const Vec3& normal,
                  const Vec3& force_on_a, bool bonded) {
    PairForce p;
    const std::uint32_t ga = sg[a], gb = sg[b];
    p.grain_a = ids[ga];
    p.sphere_a = a - sim.grain_first_sphere(ga);
    p.grain_b = ids[gb];
    p.sphere_b = b - sim.grain_first_sphere(gb);
    p.point = point;
    p.normal = normal;
    p.force_on_a = force_on_a;
    p.bonded = bonded ? 1 : 0;
    if (std::tie(p.grain_b, p.sphere_b) < std::tie(p.grain_a, p.sphere_a)) {
      std::swap(p.grain_a, p.grain_b);
      std::swap(p.sphere_a, p.sphere_b);
      p.normal = -p.normal;
      p.force_on_a = -p.force_on_a;
    }
    return p;
  };
  std::vector<PairForce> all;
  const double mu = sim.material().friction_coefficient;
  for (const auto& c : sim.contacts()) {
    if (sg[c.sphere_a] == sg[c.sphere_b] || !wanted(sg[c.sphere_a], sg[c.sphere_b])) continue;
    all.push_back(make(c.sphere_a, c.sphere_b, c.point, c.normal, c.force_on_a, false));
    const Vec3 ft = c.force_on_a - c.force_on_a.dot(c.normal) * c.normal;
    all.back().sliding = c.normal_force_n > 0 && ft.norm() >= 0.99 * mu * c.normal_force_n;
  }
  for (std::size_t k = 0; k < sim.bond_count(); ++k) {
    if (!sim.bond_intact_flags()[k]) continue;
    const auto bv = sim.bond(k);
    if (!wanted(sg[bv.sphere_a], sg[bv.sphere_b])) continue;
    Vec3 c, n;
    sim.bond_geometry(k, c, n);
    all.push_back(
        make(bv.sphere_a, bv.sphere_b, c, n, physics::bond_force_on_a(bv.state, n), true));
  }
  std::sort(all.begin(), all.end(),
            [](const PairForce& x, const PairForce& y) { return key(x) < key(y); });
  // a contact and a bond of the same sphere pair act in parallel: one pair, forces summed
  for (const auto& p : all) {
    if (!s.pairs.empty() && key(s.pairs.back()) == key(p)) {
      s.pairs.back().force_on_a += p.force_on_a;
      s.pairs.back().bonded = s.pairs.back().bonded | p.bonded;
      s.pairs.back().sliding = s.pairs.back().sliding | p.sliding;
    } else {
      s.pairs.push_back(p);
    }
  }
  return s;
}

std::vector<PairStiffness> pair_stiffnesses(const PairSnapshot& s0, const PairSnapshot& s1,
                                            double resolution) {
  std::vector<PairStiffness> out;
  auto displacement = [&](std::uint32_t id, const Vec3& c0) -> Vec3 {
    const Vec3& x0 = s0.position_by_id[id];
    const Vec3& x1 = s1.position_by_id[id];
    const Quat dq = s1.orientation_by_id[id] * s0.orientation_by_id[id].conjugate();
    return x1 + dq.normalized().toRotationMatrix() * (c0 - x0) - c0;
  };
  std::size_t j = 0;
  for (const auto& p0 : s0.pairs) {
    while (j < s1.pairs.size() && key(s1.pairs[j]) < key(p0)) ++j;
    if (j >= s1.pairs.size()) break;
    const auto& p1 = s1.pairs[j];
    if (key(p1) != key(p0) || p1.bonded != p0.bonded || p0.sliding || p1.sliding) continue;
    if (p0.grain_a >= s1.position_by_id.size() || p0.grain_b >= s1.position_by_id.size()) continue;
    const Vec3 du = displacement(p0.grain_b, p0.point) - displacement(p0.grain_a, p0.point);
    const Vec3 df = p1.force_on_a - p0.force_on_a;
    const Vec3 n = (p0.normal + p1.normal).normalized();
    const double dun = du.dot(n);
    const Vec3 dut = du - dun * n;
    const Vec3 dft = df - df.dot(n) * n;
    const double mag = du.norm();
    if (!(mag > 0) || std::fabs(dun) <= resolution * mag || dut.norm() <= resolution * mag)
      continue;
    PairStiffness r;
    r.grain_a = p0.grain_a;
    r.grain_b = p0.grain_b;
    r.point = p0.point;
    r.kn = df.dot(n) / dun;
    r.ks = dft.dot(dut) / dut.squaredNorm();
    r.du_n = dun;
    r.du_t = dut.norm();
    r.bonded = p0.bonded != 0;
    if (r.kn > 0 && r.ks > 0) out.push_back(r);
  }
  return out;
}

StiffnessSummary summarize_stiffnesses(const std::vector<PairStiffness>& p,
                                       const std::vector<double>& weights) {
  StiffnessSummary s;
  double sw = 0.0, skn = 0.0, sks = 0.0;
  std::vector<double> ratios;
  for (std::size_t i = 0; i < p.size(); ++i) {
    const double w = weights.empty() ? 1.0 : weights[i];
    if (!(w > 0)) continue;
    sw += w;
    skn += w * p[i].kn;
    sks += w * p[i].ks;
    ratios.push_back(p[i].kn / p[i].ks);
  }
  s.pairs = ratios.size();
  if (ratios.empty()) return s;
  s.kn_mean = skn / sw;
  s.ks_mean = sks / sw;
  s.ratio_of_means = s.kn_mean / s.ks_mean;
  std::sort(ratios.begin(), ratios.end());
  const std::size_t m = ratios.size() / 2;
  s.median_ratio = ratios.size() % 2 ? ratios[m] : 0.5 * (ratios[m - 1] + ratios[m]);
  return s;
}

LocalStrain local_strain(const std::vector<double>& x, const std::vector<double>& z,
                         const std::vector<double>& ux, const std::vector<double>& uz, double px,
                         double pz, double kernel_m) {
  // u(r) = u0 + G (r − p): per component a weighted least-squares plane a + b dx + c dz
  Eigen::Matrix3d A = Eigen::Matrix3d::Zero();
  Eigen::Vector3d bx = Eigen::Vector3d::Zero(), bz = Eigen::Vector3d::Zero();
  LocalStrain s;
  for (std::size_t i = 0; i < x.size(); ++i) {
    const double dx = x[i] - px, dz = z[i] - pz;
    const double r2 = dx * dx + dz * dz;
    if (r2 > 9 * kernel_m * kernel_m) continue;
    const double w = std::exp(-0.5 * r2 / (kernel_m * kernel_m));
    const Eigen::Vector3d phi(1.0, dx, dz);
    A += w * phi * phi.transpose();
    bx += w * ux[i] * phi;
    bz += w * uz[i] * phi;
    ++s.points;
  }
  if (s.points < 3) return s;
  Eigen::LDLT<Eigen::Matrix3d> ldlt(A);
  if (ldlt.info() != Eigen::Success || !(std::fabs(A.determinant()) > 0)) return s;
  const Eigen::Vector3d cx = ldlt.solve(bx), cz = ldlt.solve(bz);
  s.exx = cx(1);
  s.ezz = cz(2);
  s.exz = 0.5 * (cx(2) + cz(1));
  s.valid = std::isfinite(s.exx) && std::isfinite(s.ezz) && std::isfinite(s.exz);
  return s;
}

}  // namespace arenite::measure
