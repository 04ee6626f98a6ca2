// calibrate/search.cpp — see search.hpp. Equations: docs/physics.md, "Calibration".
#include "arenite/calibrate/search.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <nlopt.hpp>

namespace arenite::calibrate {
namespace {

constexpr double kUncontrolled = 0.05;  // |d ln y / d ln p| below this: "does not move y"
constexpr double kSvdThreshold = 1e-3;  // relative singular-value cut-off

double weight(const TargetSpec& t) {
  return 1.0 / std::log1p(t.tolerance);
}

Eigen::VectorXd weights(const std::vector<TargetSpec>& targets) {
  Eigen::VectorXd w(static_cast<Eigen::Index>(targets.size()));
  for (std::size_t i = 0; i < targets.size(); ++i)
    w(static_cast<Eigen::Index>(i)) = weight(targets[i]);
  return w;
}

std::string pct(double rel) {
  return fmt::format("{:+.1f} %", 100.0 * rel);
}

}  // namespace

const char* status_name(Status s) {
  switch (s) {
    case Status::Converged:
      return "converged";
    case Status::NotConverged:
      return "not converged";
    case Status::ConflictingTargets:
      return "conflicting targets";
  }
  return "unknown";
}

bool LinearAnalysis::feasible() const {
  return std::none_of(unmet.begin(), unmet.end(), [](bool b) { return b; });
}

void broyden_update(Eigen::MatrixXd& jacobian, const Eigen::VectorXd& du,
                    const Eigen::VectorXd& drho) {
  const double n2 = du.squaredNorm();
  if (!(n2 > 0)) return;
  jacobian += (drho - jacobian * du) * du.transpose() / n2;
}

void project_homogeneity(Eigen::MatrixXd& jacobian, const PriorJacobian& prior) {
  const Eigen::VectorXd& d = prior.homogeneity_direction;
  if (d.size() == 0) return;
  if (d.size() != jacobian.cols() ||
      prior.homogeneity_degree.size() != static_cast<std::size_t>(jacobian.rows()))
    throw std::invalid_argument("project_homogeneity: wrong sizes");
  const double dd = d.squaredNorm();
  if (!(dd > 0)) return;
  for (Eigen::Index i = 0; i < jacobian.rows(); ++i) {
    const double k = prior.homogeneity_degree[static_cast<std::size_t>(i)];
    if (!std::isfinite(k)) continue;
    jacobian.row(i) -= ((jacobian.row(i).dot(d) - k) / dd) * d.transpose();
  }
}

LinearAnalysis analyse_linear_model(const Eigen::MatrixXd& jacobian, const Eigen::VectorXd& rho,
                                    const std::vector<TargetSpec>& targets,
                                    const Eigen::VectorXd& du_lower,
                                    const Eigen::VectorXd& du_upper) {
  const Eigen::Index nt = jacobian.rows(), np = jacobian.cols();
  if (nt != rho.size() || nt != static_cast<Eigen::Index>(targets.size()) ||
      du_lower.size() != np || du_upper.size() != np || np > 8) {
    throw std::invalid_argument(
        "analyse_linear_model: inconsistent sizes (or more than 8 parameters)");
  }
  const Eigen::VectorXd w = weights(targets);
  const Eigen::MatrixXd a = w.asDiagonal() * jacobian;
  const Eigen::VectorXd b = -(w.asDiagonal() * rho);

  Eigen::VectorXd best = Eigen::VectorXd::Zero(np);
  double best_cost = std::numeric_limits<double>::infinity();
  int combos = 1;
  for (Eigen::Index j = 0; j < np; ++j) combos *= 3;
  for (int c = 0; c < combos; ++c) {
    // state per parameter: 0 free, 1 at lower bound, 2 at upper bound
    std::vector<int> state(static_cast<std::size_t>(np));
    int code = c;
    for (Eigen::Index j = 0; j < np; ++j) {
      state[static_cast<std::size_t>(j)] = code % 3;
      code /= 3;
    }
    Eigen::VectorXd du = Eigen::VectorXd::Zero(np);
    std::vector<Eigen::Index> free;
    for (Eigen::Index j = 0; j < np; ++j) {
      const int s = state[static_cast<std::size_t>(j)];
      if (s == 0) free.push_back(j);
      if (s == 1) du(j) = du_lower(j);
      if (s == 2) du(j) = du_upper(j);
    }
    Eigen::VectorXd rhs = b - a * du;
    if (!free.empty()) {
      Eigen::MatrixXd af(nt, static_cast<Eigen::Index>(free.size()));
      for (std::size_t k = 0; k < free.size(); ++k)
        af.col(static_cast<Eigen::Index>(k)) = a.col(free[k]);
      Eigen::JacobiSVD<Eigen::MatrixXd> svd(af, Eigen::ComputeThinU | Eigen::ComputeThinV);
      svd.setThreshold(kSvdThreshold);
      const Eigen::VectorXd x = svd.solve(rhs);
      bool inside = true;
      for (std::size_t k = 0; k < free.size(); ++k) {
        const Eigen::Index j = free[k];
        du(j) = x(static_cast<Eigen::Index>(k));
        if (du(j) < du_lower(j) - 1e-12 || du(j) > du_upper(j) + 1e-12) inside = false;
      }
      if (!inside) continue;
    }
    const double cost = (a * du - b).squaredNorm();
    if (cost < best_cost * (1 - 1e-12) ||
        (cost <= best_cost * (1 + 1e-12) && du.norm() < best.norm())) {
      best_cost = cost;
      best = du;
    }
  }

  LinearAnalysis out;
  out.log_step.assign(best.data(), best.data() + np);
  const Eigen::VectorXd pred = rho + jacobian * best;
  for (Eigen::Index i = 0; i < nt; ++i) {
    const auto& t = targets[static_cast<std::size_t>(i)];
    const double rel = std::expm1(pred(i));
    out.predicted_relative_errors.push_back(rel);
    out.unmet.push_back(std::abs(rel) > t.tolerance * (1 + 1e-9));
    out.uncontrolled.push_back(np == 0 || jacobian.row(i).cwiseAbs().maxCoeff() < kUncontrolled);
    out.worst_excess = std::max(out.worst_excess, std::abs(rel) / t.tolerance);
  }
  for (Eigen::Index j = 0; j < np; ++j) {
    const double span = std::max(1e-9, 1e-6 * (du_upper(j) - du_lower(j)));
    out.at_bound.push_back(std::abs(best(j) - du_lower(j)) < span ||
                           std::abs(best(j) - du_upper(j)) < span);
  }
  if (np > 0) {
    Eigen::JacobiSVD<Eigen::MatrixXd> svd(a);
    svd.setThreshold(kSvdThreshold);
    out.rank = static_cast<int>(svd.rank());
  }
  out.jacobian = jacobian;
  return out;
}

std::string LinearAnalysis::describe(const std::vector<ParameterSpec>& params,
                                     const std::vector<TargetSpec>& targets) const {
  if (feasible()) {
    return "the linearised model reaches every target within its tolerance with the free "
           "parameters";
  }
  std::vector<std::string> parts;
  std::vector<std::size_t> missed, conflicting;
  for (std::size_t i = 0; i < targets.size(); ++i) {
    if (unmet[i]) missed.push_back(i);
    // a residual of at least half a tolerance at the least-squares optimum is part of the
    // conflict: the free parameters trade it against the other targets
    if (std::abs(std::log1p(predicted_relative_errors[i])) * weight(targets[i]) >= 0.5 &&
        !uncontrolled[i])
      conflicting.push_back(i);
  }
  for (std::size_t i : missed) {
    if (!uncontrolled[i]) continue;
    std::size_t jmax = 0;
    double smax = 0;
    for (std::size_t j = 0; j < params.size(); ++j) {
      const double s =
          std::abs(jacobian(static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(j)));
      if (s >= smax) smax = s, jmax = j;
    }
    parts.push_back(fmt::format(
        "{} cannot be reached: it depends on none of the free parameters (largest |d ln {} / d "
        "ln p| = {:.3f}, for {}); the best is {} off the target {} (tolerance {:.1f} %)",
        targets[i].name, targets[i].name, smax, params.empty() ? "-" : params[jmax].name,
        pct(predicted_relative_errors[i]), targets[i].value, 100 * targets[i].tolerance));
  }
  if (conflicting.size() >= 2) {
    std::vector<std::string> names, offs;
    for (std::size_t i : conflicting) {
      names.push_back(targets[i].name);
      offs.push_back(fmt::format("{} {} (tolerance {:.1f} %)", targets[i].name,
                                 pct(predicted_relative_errors[i]), 100 * targets[i].tolerance));
    }
    parts.push_back(fmt::format(
        "targets {} cannot be met together with the free parameters (weighted Jacobian rank {} "
        "for {} targets): the least-squares compromise leaves {}",
        fmt::join(names, ", "), rank, targets.size(), fmt::join(offs, ", ")));
  } else {
    for (std::size_t i : missed) {
      if (uncontrolled[i]) continue;
      parts.push_back(
          fmt::format("{} cannot be reached within the parameter bounds: the best is {} "
                      "off the target {} (tolerance {:.1f} %)",
                      targets[i].name, pct(predicted_relative_errors[i]), targets[i].value,
                      100 * targets[i].tolerance));
    }
  }
  std::vector<std::string> bound;
  for (std::size_t j = 0; j < params.size(); ++j)
    if (at_bound[j]) bound.push_back(params[j].name);
  if (!bound.empty())
    parts.push_back(fmt::format("at the compromise {} sit(s) on a bound", fmt::join(bound, ", ")));
  return fmt::format("{}", fmt::join(parts, "; "));
}

namespace {

struct Searcher {
  const std::vector<ParameterSpec>& params;
  const std::vector<TargetSpec>& targets;
  const BatchModel& model;
  const SearchOptions& opt;
  const SearchObserver& observer;
  const PriorJacobian* prior = nullptr;
  SearchResult res;
  Eigen::VectorXd ulo, uhi;
  std::size_t np, nt;

  Searcher(const std::vector<ParameterSpec>& p, const std::vector<TargetSpec>& t,
           const BatchModel& m, const SearchOptions& o, const SearchObserver& obs)
      : params(p), targets(t), model(m), opt(o), observer(obs), np(p.size()), nt(t.size()) {
    ulo.resize(static_cast<Eigen::Index>(np));
    uhi.resize(static_cast<Eigen::Index>(np));
    for (std::size_t j = 0; j < np; ++j) {
      ulo(static_cast<Eigen::Index>(j)) = std::log(p[j].lower);
      uhi(static_cast<Eigen::Index>(j)) = std::log(p[j].upper);
    }
  }

  int remaining() const { return opt.max_evaluations - static_cast<int>(res.evaluations.size()); }

  Eigen::VectorXd u_of(const Evaluation& e) const {
    Eigen::VectorXd u(static_cast<Eigen::Index>(np));
    for (std::size_t j = 0; j < np; ++j) u(static_cast<Eigen::Index>(j)) = std::log(e.params[j]);
    return u;
  }
  Eigen::VectorXd rho_of(const Evaluation& e) const {
    Eigen::VectorXd r(static_cast<Eigen::Index>(nt));
    for (std::size_t i = 0; i < nt; ++i)
      r(static_cast<Eigen::Index>(i)) = std::log(e.values[i] / targets[i].value);
    return r;
  }
  double linear_cost(const Eigen::VectorXd& rho, const Eigen::MatrixXd& j,
                     const Eigen::VectorXd& du) const {
    return (weights(targets).asDiagonal() * (rho + j * du)).squaredNorm();
  }

  /// Evaluates the points; throws BudgetExhausted when they do not fit the budget.
  std::vector<int> evaluate(const std::vector<Eigen::VectorXd>& us,
                            const std::vector<std::string>& roles) {
    if (static_cast<int>(us.size()) > remaining())
      throw BudgetExhausted("evaluation budget exhausted");
    std::vector<std::vector<double>> pts;
    for (const auto& u : us) {
      std::vector<double> p(np);
      for (std::size_t j = 0; j < np; ++j) {
        const double uj =
            std::clamp(u(static_cast<Eigen::Index>(j)), ulo(static_cast<Eigen::Index>(j)),
                       uhi(static_cast<Eigen::Index>(j)));
        p[j] = std::exp(uj);
      }
      pts.push_back(std::move(p));
    }
    const auto values = model(pts, roles);
    if (values.size() != pts.size())
      throw std::logic_error("calibration model returned the wrong number of points");
    std::vector<int> idx;
    for (std::size_t k = 0; k < pts.size(); ++k) {
      Evaluation e;
      e.index = static_cast<int>(res.evaluations.size());
      e.role = roles[k];
      e.params = pts[k];
      e.values = values[k];
      if (e.values.size() != nt)
        throw std::logic_error("calibration model returned the wrong number of targets");
      e.ok = true;
      e.within_tolerance = true;
      double cost = 0;
      for (std::size_t i = 0; i < nt; ++i) {
        const double y = e.values[i];
        const bool good = std::isfinite(y) && y > 0;
        e.ok = e.ok && good;
        const double rel =
            good ? y / targets[i].value - 1 : std::numeric_limits<double>::quiet_NaN();
        e.relative_errors.push_back(rel);
        e.within_tolerance = e.within_tolerance && good && std::abs(rel) <= targets[i].tolerance;
        if (good) cost += std::pow(std::log(y / targets[i].value) * weight(targets[i]), 2);
      }
      e.cost = e.ok ? cost : std::numeric_limits<double>::infinity();
      e.within_tolerance = e.within_tolerance && e.ok;
      res.evaluations.push_back(e);
      idx.push_back(e.index);
      if (e.within_tolerance && res.converged_at < 0) res.converged_at = e.index + 1;
      if (observer) observer(res.evaluations.back());
    }
    return idx;
  }

  const Evaluation& best() const { return res.evaluations[static_cast<std::size_t>(res.best)]; }
  void consider(int i) {
    if (res.best < 0 || res.evaluations[static_cast<std::size_t>(i)].cost < best().cost)
      res.best = i;
  }

  /// One-sided probe of every column in `cols` around the point u (parallel batch).
  std::vector<int> probe(const Eigen::VectorXd& u, const std::vector<std::size_t>& cols,
                         const std::string& role) {
    std::vector<Eigen::VectorXd> us;
    for (std::size_t j : cols) {
      Eigen::VectorXd v = u;
      const auto jj = static_cast<Eigen::Index>(j);
      v(jj) = u(jj) + opt.probe_log_step <= uhi(jj) ? u(jj) + opt.probe_log_step
                                                    : u(jj) - opt.probe_log_step;
      us.push_back(v);
    }
    return evaluate(us, std::vector<std::string>(us.size(), role));
  }

  bool jacobian_column_from(Eigen::MatrixXd& j, std::size_t col, const Evaluation& base,
                            const Evaluation& p) const {
    if (!base.ok || !p.ok) return false;
    const double du = std::log(p.params[col]) - std::log(base.params[col]);
    if (du == 0) return false;
    j.col(static_cast<Eigen::Index>(col)) = (rho_of(p) - rho_of(base)) / du;
    return true;
  }

  LinearAnalysis analyse(const Eigen::MatrixXd& j, double trust) const {
    const Eigen::VectorXd u = u_of(best());
    Eigen::VectorXd lo = ulo - u, hi = uhi - u;
    if (trust > 0) {
      lo = lo.cwiseMax(-trust);
      hi = hi.cwiseMin(trust);
    }
    return analyse_linear_model(j, rho_of(best()), targets, lo, hi);
  }

  bool all_measured() const {
    return std::all_of(res.measured.begin(), res.measured.end(), [](bool b) { return b; });
  }

  void run(const PriorJacobian& prior_in) {
    prior = &prior_in;
    Eigen::MatrixXd& jac = res.jacobian;
    jac = prior_in.values;
    res.measured.assign(np, false);
    Eigen::VectorXd u0(static_cast<Eigen::Index>(np));
    for (std::size_t j = 0; j < np; ++j)
      u0(static_cast<Eigen::Index>(j)) = std::log(params[j].initial);
    std::vector<std::size_t> unknown;
    for (std::size_t j = 0; j < np; ++j)
      if (!prior_in.known[j]) unknown.push_back(j);
    if (static_cast<int>(unknown.size()) + 1 > opt.max_evaluations)
      throw std::invalid_argument(
          fmt::format("search: {} evaluations cannot cover the start and {} probes",
                      opt.max_evaluations, unknown.size()));

    // 1. the start and the probes of the columns without a prior, as one parallel batch
    std::vector<Eigen::VectorXd> first{u0};
    std::vector<std::string> roles{"start"};
    for (std::size_t j : unknown) {
      Eigen::VectorXd v = u0;
      const auto jj = static_cast<Eigen::Index>(j);
      v(jj) = u0(jj) + opt.probe_log_step <= uhi(jj) ? u0(jj) + opt.probe_log_step
                                                     : u0(jj) - opt.probe_log_step;
      first.push_back(v);
      roles.push_back("probe");
    }
    const auto idx = evaluate(first, roles);
    res.best = idx[0];
    const Evaluation start = res.evaluations[static_cast<std::size_t>(idx[0])];
    if (!start.ok) {
      res.status = Status::NotConverged;
      res.message =
          "the simulation at the starting point failed (see its log): nothing to calibrate from";
      return;
    }
    for (std::size_t k = 0; k < unknown.size(); ++k) {
      const auto& p = res.evaluations[static_cast<std::size_t>(idx[k + 1])];
      if (jacobian_column_from(jac, unknown[k], start, p)) res.measured[unknown[k]] = true;
      // a failed probe leaves the prior column (zero) in place, unmeasured
    }
    for (std::size_t k = 1; k < idx.size(); ++k) consider(idx[k]);

    // 2. trust-region Gauss–Newton with Broyden updates
    double trust = opt.max_log_step;
    int stalls = 0;
    bool to_fallback = false;
    while (!best().within_tolerance) {
      const LinearAnalysis global = analyse(jac, 0);
      if (all_measured() && !global.feasible() && global.worst_excess > opt.conflict_tolerances) {
        res.status = Status::ConflictingTargets;
        res.message =
            "stopped early: the measured Jacobian shows the targets cannot be met together";
        return;
      }
      if (remaining() < 1) return;
      const LinearAnalysis local = analyse(jac, trust);
      Eigen::VectorXd du =
          Eigen::Map<const Eigen::VectorXd>(local.log_step.data(), static_cast<Eigen::Index>(np));
      if (du.cwiseAbs().maxCoeff() < 1e-4) {
        if (all_measured() && !global.feasible()) {
          res.status = Status::ConflictingTargets;
          res.message = "the secant step is zero: the linearised model's best point is here";
          return;
        }
        std::vector<std::size_t> unmeasured;
        for (std::size_t j = 0; j < np; ++j)
          if (!res.measured[j]) unmeasured.push_back(j);
        if (!unmeasured.empty() && remaining() >= static_cast<int>(unmeasured.size())) {
          // the prior says "stay": measure what the prior only assumed before trusting it
          const Evaluation b = best();
          const auto idx = probe(u_of(b), unmeasured, "probe");
          for (std::size_t k = 0; k < unmeasured.size(); ++k) {
            if (jacobian_column_from(jac, unmeasured[k], b,
                                     res.evaluations[static_cast<std::size_t>(idx[k])]))
              res.measured[unmeasured[k]] = true;
            consider(idx[k]);
          }
          continue;
        }
        to_fallback = true;
        break;
      }
      const Evaluation from = best();
      const Eigen::VectorXd rho0 = rho_of(from);
      const double predicted = linear_cost(rho0, jac, du);
      const int i = evaluate({u_of(from) + du}, {"newton"})[0];
      const Evaluation& e = res.evaluations[static_cast<std::size_t>(i)];
      if (!e.ok) {
        trust = std::max(du.cwiseAbs().maxCoeff() / 4, 1e-3);
        if (++stalls >= 2) {
          to_fallback = true;
          break;
        }
        continue;
      }
      const Eigen::VectorXd step = u_of(e) - u_of(from);
      broyden_update(jac, step, rho_of(e) - rho0);
      project_homogeneity(jac, *prior);
      // a step measures the columns it moves along; along the homogeneity direction it
      // only confirms what the constraint already says, so that part does not count
      Eigen::VectorXd informative = step;
      const Eigen::VectorXd& d = prior->homogeneity_direction;
      if (d.size() == step.size() && d.squaredNorm() > 0)
        informative -= (step.dot(d) / d.squaredNorm()) * d;
      if (informative.norm() > 1e-3)
        for (std::size_t j = 0; j < np; ++j)
          if (std::abs(informative(static_cast<Eigen::Index>(j))) >= 0.3 * informative.norm())
            res.measured[j] = true;
      if (e.cost < from.cost) {
        const double ratio = (from.cost - e.cost) / std::max(from.cost - predicted, 1e-300);
        if (ratio > 0.5) trust = std::min(2 * trust, opt.max_log_step);
        stalls = e.cost < 0.5 * from.cost ? 0 : stalls + 1;
        consider(i);
      } else {
        trust = std::max(du.cwiseAbs().maxCoeff() / 4, 1e-3);
        ++stalls;
      }
      if (stalls >= 2) {
        to_fallback = true;
        break;
      }
    }
    if (to_fallback && !best().within_tolerance && opt.fallback != Fallback::None &&
        remaining() > 0) {
      fallback(trust);
    }
  }

  void fallback(double trust) {
    res.used_fallback = true;
    const auto alg = opt.fallback == Fallback::Bobyqa ? nlopt::LN_BOBYQA : nlopt::LN_NELDERMEAD;
    nlopt::opt o(alg, static_cast<unsigned>(np));
    std::vector<double> lo(ulo.data(), ulo.data() + np), hi(uhi.data(), uhi.data() + np);
    o.set_lower_bounds(lo);
    o.set_upper_bounds(hi);
    o.set_maxeval(remaining() + 1);  // the first call is the known best point
    std::vector<double> step(np);
    for (std::size_t j = 0; j < np; ++j)
      step[j] = std::clamp(std::min(trust, 0.3), 0.02, std::max(0.02, 0.5 * (hi[j] - lo[j])));
    o.set_initial_step(step);
    const Eigen::VectorXd ub = u_of(best());
    std::vector<double> x(ub.data(), ub.data() + np);
    struct Ctx {
      Searcher* s;
      Eigen::VectorXd u_start;
      double cost_start;
    } ctx{this, ub, best().cost};
    o.set_min_objective(
        [](unsigned n, const double* xv, double*, void* data) -> double {
          auto* c = static_cast<Ctx*>(data);
          Eigen::VectorXd u = Eigen::Map<const Eigen::VectorXd>(xv, n);
          if ((u - c->u_start).cwiseAbs().maxCoeff() == 0)
            return std::isfinite(c->cost_start) ? c->cost_start : 1e300;
          Searcher& s = *c->s;
          if (s.best().within_tolerance) throw nlopt::forced_stop();
          int i = -1;
          try {
            i = s.evaluate({u}, {"fallback"})[0];
          } catch (const BudgetExhausted&) {
            throw nlopt::forced_stop();
          }
          const Evaluation e = s.res.evaluations[static_cast<std::size_t>(i)];
          if (e.ok && s.best().ok) {
            const Eigen::VectorXd step = s.u_of(e) - s.u_of(s.best());
            broyden_update(s.res.jacobian, step, s.rho_of(e) - s.rho_of(s.best()));
            project_homogeneity(s.res.jacobian, *s.prior);
          }
          s.consider(i);
          if (s.best().within_tolerance) throw nlopt::forced_stop();
          return std::isfinite(e.cost) ? e.cost : 1e300;
        },
        &ctx);
    double f = 0;
    try {
      o.optimize(x, f);
    } catch (const nlopt::forced_stop&) {
    } catch (const std::runtime_error&) {  // nlopt::roundoff_limited and kin: keep the best point
    }
  }

  void finish() {
    if (res.best < 0) return;
    res.sensitivity = res.jacobian;
    const std::size_t measured =
        static_cast<std::size_t>(std::count(res.measured.begin(), res.measured.end(), true));
    res.sensitivity_source = fmt::format(
        "secant (Broyden) estimate from the runs; {} of {} columns measured", measured, np);
    if (best().within_tolerance && opt.sensitivity_probes && remaining() >= static_cast<int>(np)) {
      std::vector<std::size_t> cols(np);
      for (std::size_t j = 0; j < np; ++j) cols[j] = j;
      const Evaluation b = best();
      std::vector<int> idx;
      try {
        idx = probe(u_of(b), cols, "sensitivity");
      } catch (const BudgetExhausted&) {
      }
      if (idx.size() == np) {
        Eigen::MatrixXd s = res.jacobian;
        int got = 0;
        for (std::size_t j = 0; j < np; ++j)
          if (jacobian_column_from(s, j, b, res.evaluations[static_cast<std::size_t>(idx[j])]))
            ++got;
        res.sensitivity = s;
        res.sensitivity_source = fmt::format(
            "one-sided finite differences around the optimum (step {:.3g} in ln p); {} of {} "
            "probes succeeded",
            opt.probe_log_step, got, np);
        // the probes are the best estimate of the Jacobian now; the best point stays the one
        // found by the search (a probe within tolerance does not replace it)
        res.jacobian = s;
      }
    }
    res.analysis = analyse(res.sensitivity, 0);
    if (best().within_tolerance) {
      res.status = Status::Converged;
      if (res.message.empty())
        res.message = fmt::format("every target within its tolerance after {} evaluation(s)",
                                  res.converged_at);
    } else if (res.status != Status::ConflictingTargets) {
      if (best().ok && !res.analysis.feasible() && all_measured() &&
          res.analysis.worst_excess > opt.conflict_tolerances) {
        res.status = Status::ConflictingTargets;
        if (res.message.empty())
          res.message =
              "evaluation budget spent; the linearised model at the best point cannot meet the "
              "targets together";
      } else {
        res.status = Status::NotConverged;
        if (res.message.empty() && best().ok && !res.analysis.feasible())
          res.message = fmt::format(
              "evaluation budget spent before the targets were met; the linearised model's best "
              "point misses by {:.2f} tolerances, within the conflict threshold {:g} (or with "
              "unmeasured Jacobian columns): not a proven conflict",
              res.analysis.worst_excess, opt.conflict_tolerances);
        if (res.message.empty())
          res.message = remaining() <= 0
                            ? "evaluation budget spent before the targets were met (the linearised "
                              "model says they are reachable: raise max_simulations)"
                            : "the search stalled before the targets were met";
      }
    }
  }
};

}  // namespace

SearchResult search(const std::vector<ParameterSpec>& params,
                    const std::vector<TargetSpec>& targets, const PriorJacobian& prior,
                    const BatchModel& model, const SearchOptions& options,
                    const SearchObserver& observer) {
  if (params.empty() || params.size() > 8)
    throw std::invalid_argument("search: 1 to 8 free parameters");
  if (targets.empty()) throw std::invalid_argument("search: no targets");
  for (const auto& p : params)
    if (!(p.lower > 0 && p.lower <= p.initial && p.initial <= p.upper))
      throw std::invalid_argument("search: parameter " + p.name +
                                  " needs 0 < lower <= initial <= upper");
  for (const auto& t : targets)
    if (!(t.value > 0 && t.tolerance > 0))
      throw std::invalid_argument("search: target " + t.name + " needs value > 0, tolerance > 0");
  if (prior.values.rows() != static_cast<Eigen::Index>(targets.size()) ||
      prior.values.cols() != static_cast<Eigen::Index>(params.size()) ||
      prior.known.size() != params.size())
    throw std::invalid_argument("search: prior Jacobian has the wrong shape");
  Searcher s(params, targets, model, options, observer);
  try {
    s.run(prior);
  } catch (const BudgetExhausted&) {
  }
  s.finish();
  return s.res;
}

}  // namespace arenite::calibrate
