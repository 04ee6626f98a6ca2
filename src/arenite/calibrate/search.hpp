// calibrate/search.hpp — the calibration search, independent of any simulation.
//
// Promise: search() finds positive parameters p (within their bounds) such that every
// target value y_i(p) is within its relative tolerance of the target t_i, calling the
// model — any callable that maps a batch of parameter points to target values — as few
// times as it can. It works in log space (u = ln p, rho_i = ln(y_i/t_i)), where the
// bonded-particle model's dependences are near power laws (E ∝ modulus scale, peak
// strength ∝ strength scale): a bounded, trust-region Gauss–Newton step on a Jacobian
// J_ij = d ln y_i / d ln p_j that starts from a prior (or finite-difference probes, run as
// one parallel batch) and is corrected by Broyden's secant update after every step; when
// the secant step stalls, NLopt's derivative-free Nelder–Mead (or BOBYQA) continues from
// the best point. Every evaluation is recorded. When the targets cannot be met together,
// analyse_linear_model() — the bounded least-squares optimum of the linearised model —
// names the targets that stay outside their tolerance and by how much, and the search
// returns Status::ConflictingTargets instead of a silent compromise. Equations and sources:
// docs/physics.md, "Calibration".
#pragma once

#include <functional>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

// GCC 12 with -march=native (AVX-512) reports false -Wmaybe-uninitialized warnings inside
// Eigen's dynamic-size matrix-vector kernels (GCC bug 105593, in the compiler's own
// avx512fintrin.h); they are silenced for the translation units that use this header.
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#endif
#include <Eigen/Dense>

namespace arenite::calibrate {

struct ParameterSpec {
  std::string name;
  double initial = 1.0;  ///< > 0
  double lower = 0.1;    ///< > 0, <= initial
  double upper = 10.0;   ///< >= initial
};

struct TargetSpec {
  std::string name;
  double value = 1.0;       ///< > 0
  double tolerance = 0.05;  ///< relative: |y/t - 1| <= tolerance
};

/// Target values at one point; NaN where the measurement failed.
using TargetValues = std::vector<double>;

/// Evaluates a batch of points (natural units, one vector per point); the points of one
/// batch are independent and may run in parallel. `roles` says why each point is asked
/// for ("start", "probe", "newton", "fallback", "sensitivity"). Must return one
/// TargetValues (size = number of targets) per point, or throw BudgetExhausted.
using BatchModel = std::function<std::vector<TargetValues>(
    const std::vector<std::vector<double>>& points, const std::vector<std::string>& roles)>;

/// Thrown by a model that cannot afford the batch it was asked for.
class BudgetExhausted : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

enum class Fallback { NelderMead, Bobyqa, None };
enum class Status { Converged, NotConverged, ConflictingTargets };
const char* status_name(Status s);

struct SearchOptions {
  int max_evaluations = 8;
  double probe_log_step = 0.2;      ///< finite-difference step in ln p
  double max_log_step = 1.3862944;  ///< trust region in ln p (ln 4)
  bool sensitivity_probes = true;   ///< once converged, probe each parameter around the optimum
  Fallback fallback = Fallback::NelderMead;
  /// The search stops early as "conflicting" when, with every Jacobian column measured,
  /// the linear model's best point leaves a target beyond this many tolerances.
  double conflict_tolerances = 2.0;
};

/// J_ij = d ln y_i / d ln p_j before any run; `known[j]` false means "probe column j".
struct PriorJacobian {
  Eigen::MatrixXd values;
  std::vector<bool> known;
  /// Optional homogeneity of the model: for every target i with a finite degree k_i,
  /// y_i(exp(t d) p) = exp(k_i t) y_i(p), i.e. J.row(i) . d = k_i. Kept exactly after every
  /// secant update by the least-change projection J_i -= ((J_i . d - k_i)/(d . d)) d.
  /// (Bonded particles: scaling all moduli and strengths together scales every stress.)
  Eigen::VectorXd homogeneity_direction{};   ///< size = parameters, or empty (none)
  std::vector<double> homogeneity_degree{};  ///< per target; NaN = unconstrained
};

/// The least-change projection of `jacobian` onto the homogeneity constraints of `prior`.
void project_homogeneity(Eigen::MatrixXd& jacobian, const PriorJacobian& prior);

struct Evaluation {
  int index = 0;
  std::string role;
  std::vector<double> params;
  TargetValues values;
  std::vector<double> relative_errors;                    ///< y/t - 1 (NaN when failed)
  double cost = std::numeric_limits<double>::infinity();  ///< sum (ln(y/t)/ln(1+tol))^2
  bool ok = false;                                        ///< every value finite and > 0
  bool within_tolerance = false;
};

/// The bounded least-squares optimum of the linearised model rho + J du around a point.
struct LinearAnalysis {
  std::vector<double> log_step;                   ///< du at the optimum
  std::vector<double> predicted_relative_errors;  ///< exp(rho + J du) - 1 per target
  std::vector<bool> unmet;                        ///< |predicted| > tolerance
  std::vector<bool> uncontrolled;                 ///< every |J_ij| < 0.05 over the free parameters
  std::vector<bool> at_bound;                     ///< per parameter: the optimum sits on a bound
  int rank = 0;                                   ///< of the weighted Jacobian (SVD, relative 1e-3)
  double worst_excess = 0.0;                      ///< max |predicted| / tolerance
  Eigen::MatrixXd jacobian;                       ///< the Jacobian analysed
  bool feasible() const;
  /// Human-readable: which targets conflict (or cannot move) and by how much.
  std::string describe(const std::vector<ParameterSpec>& params,
                       const std::vector<TargetSpec>& targets) const;
};

/// du within [du_lower, du_upper] (per parameter) minimising sum(w_i (rho_i + J du)_i)^2,
/// w_i = 1/ln(1+tol_i); exact by active-set enumeration (3^n sets, n <= 8), rank-deficient
/// sub-problems by the minimum-norm (truncated SVD) solution.
LinearAnalysis analyse_linear_model(const Eigen::MatrixXd& jacobian, const Eigen::VectorXd& rho,
                                    const std::vector<TargetSpec>& targets,
                                    const Eigen::VectorXd& du_lower,
                                    const Eigen::VectorXd& du_upper);

/// Broyden's rank-one secant update: J += (drho - J du) du^T / (du^T du).
void broyden_update(Eigen::MatrixXd& jacobian, const Eigen::VectorXd& du,
                    const Eigen::VectorXd& drho);

struct SearchResult {
  Status status = Status::NotConverged;
  std::vector<Evaluation> evaluations;
  int best = -1;             ///< index into evaluations
  int converged_at = -1;     ///< number of evaluations when the targets were first met (-1: never)
  Eigen::MatrixXd jacobian;  ///< last secant/probe estimate at the best point
  std::vector<bool> measured;      ///< per column: measured by a probe or a step
  Eigen::MatrixXd sensitivity;     ///< d ln y / d ln p around the best point
  std::string sensitivity_source;  ///< how `sensitivity` was obtained
  LinearAnalysis analysis;         ///< at the best point with the final Jacobian
  bool used_fallback = false;
  std::string message;
};

/// Progress callback, called after each evaluation.
using SearchObserver = std::function<void(const Evaluation&)>;

SearchResult search(const std::vector<ParameterSpec>& params,
                    const std::vector<TargetSpec>& targets, const PriorJacobian& prior,
                    const BatchModel& model, const SearchOptions& options,
                    const SearchObserver& observer = {});

}  // namespace arenite::calibrate
