// tests/calibrate/search_test.cpp — the calibration search on analytic models (no
// simulation): secant/Newton convergence from 2x off, Broyden's secant equation, the
// bounded least-squares analysis, and the naming of conflicting or unreachable targets.
#include "arenite/calibrate/search.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace arenite::calibrate {
namespace {

// A power-law stand-in for the bonded-particle model: E ∝ m^1 s^0.02, UCS ∝ s^0.97 m^0.03
// (close to, but not exactly, the proportional prior).
struct PowerLawModel {
  int calls = 0;
  int points = 0;
  std::vector<double> operator()(double m, double s) const {
    return {4.3 * std::pow(m, 1.0) * std::pow(s, 0.02),
            96.8 * std::pow(s, 0.97) * std::pow(m, 0.03)};
  }
};

PriorJacobian proportional_prior() {
  PriorJacobian p;
  p.values = Eigen::MatrixXd::Zero(2, 2);
  p.values(0, 0) = 1;  // d ln E / d ln modulus_scale
  p.values(1, 1) = 1;  // d ln UCS / d ln strength_scale
  p.known = {true, true};
  return p;
}

TEST(Search, ConvergesFromTwiceOffInFewEvaluations) {
  PowerLawModel f;
  // the exact solution of 4.3 m s^0.02 = 18.6 and 96.8 s^0.97 m^0.03 = 125 (log-linear)
  Eigen::Matrix2d a;
  a << 1.0, 0.02, 0.03, 0.97;
  const Eigen::Vector2d b(std::log(18.6 / 4.3), std::log(125 / 96.8));
  const Eigen::Vector2d x = a.inverse() * b;
  const double m_true = std::exp(x(0)), s_true = std::exp(x(1));
  std::vector<ParameterSpec> params{{"modulus_scale", 2 * m_true, 0.1, 100},
                                    {"strength_scale", 0.5 * s_true, 0.1, 100}};
  std::vector<TargetSpec> targets{{"youngs_modulus_gpa", 18.6, 0.05}, {"ucs_mpa", 125, 0.05}};
  int batches = 0;
  std::size_t max_batch = 0;
  BatchModel model = [&](const std::vector<std::vector<double>>& pts,
                         const std::vector<std::string>&) {
    ++batches;
    max_batch = std::max(max_batch, pts.size());
    std::vector<TargetValues> out;
    for (const auto& p : pts) out.push_back(f(p[0], p[1]));
    return out;
  };
  SearchOptions opt;
  opt.max_evaluations = 8;
  const auto r = search(params, targets, proportional_prior(), model, opt);
  EXPECT_EQ(r.status, Status::Converged) << r.message;
  EXPECT_LE(r.converged_at, 3);
  EXPECT_GE(r.converged_at, 2);  // the start is 2x off: it cannot be within 5 %
  const auto& best = r.evaluations[static_cast<std::size_t>(r.best)];
  EXPECT_NEAR(best.params[0] / m_true, 1.0, 0.05);
  EXPECT_NEAR(best.params[1] / s_true, 1.0, 0.05);
  for (double e : best.relative_errors) EXPECT_LE(std::abs(e), 0.05);
  // the sensitivity probes around the optimum ran as one batch of two and recover the exponents
  EXPECT_EQ(max_batch, 2u);
  EXPECT_NE(r.sensitivity_source.find("finite differences"), std::string::npos);
  EXPECT_NEAR(r.sensitivity(0, 0), 1.0, 1e-6);
  EXPECT_NEAR(r.sensitivity(0, 1), 0.02, 1e-6);
  EXPECT_NEAR(r.sensitivity(1, 0), 0.03, 1e-6);
  EXPECT_NEAR(r.sensitivity(1, 1), 0.97, 1e-6);
  EXPECT_EQ(static_cast<int>(r.evaluations.size()), r.converged_at + 2);
}

// A homogeneous stand-in where the macroscopic response depends on the ratio r = s/m:
// E = m g(r), UCS = m h(r) (scaling m and s together scales every stress), with
// g = 10 r^0.3 and h = 150 r^1.5 far from the proportional prior.
TEST(Search, TheHomogeneityConstraintRepairsAFarOffPriorFromTwiceOff) {
  const double r_true = std::pow(125.0 / 18.6 / 15.0, 1 / 1.2);
  const double m_true = 18.6 / (10 * std::pow(r_true, 0.3)), s_true = r_true * m_true;
  std::vector<TargetSpec> targets{{"youngs_modulus_gpa", 18.6, 0.05}, {"ucs_mpa", 125, 0.05}};
  BatchModel model = [](const std::vector<std::vector<double>>& pts,
                        const std::vector<std::string>&) {
    std::vector<TargetValues> out;
    for (const auto& p : pts) {
      const double r = p[1] / p[0];
      out.push_back({p[0] * 10 * std::pow(r, 0.3), p[0] * 150 * std::pow(r, 1.5)});
    }
    return out;
  };
  for (const auto& [fm, fs] :
       std::vector<std::pair<double, double>>{{2, 0.5}, {0.5, 2}, {2, 2}, {0.5, 0.5}}) {
    std::vector<ParameterSpec> params{{"modulus_scale", fm * m_true, 0.05, 50},
                                      {"strength_scale", fs * s_true, 0.05, 50}};
    PriorJacobian prior = proportional_prior();
    prior.homogeneity_direction = Eigen::VectorXd::Ones(2);
    prior.homogeneity_degree = {1.0, 1.0};
    SearchOptions opt;
    opt.sensitivity_probes = false;
    const auto r = search(params, targets, prior, model, opt);
    EXPECT_EQ(r.status, Status::Converged) << fm << "," << fs << ": " << r.message;
    EXPECT_LE(r.converged_at, fm == fs ? 2 : 6) << fm << "," << fs;
    // the secant estimate keeps J (1,1)^T = (1,1) exactly
    EXPECT_NEAR(r.jacobian.row(0).sum(), 1.0, 1e-12);
    EXPECT_NEAR(r.jacobian.row(1).sum(), 1.0, 1e-12);
  }
}

TEST(Search, ProjectHomogeneityIsTheLeastChangeProjection) {
  Eigen::MatrixXd j(2, 2);
  j << 1.0, 0.4, 0.2, 0.3;
  PriorJacobian p{Eigen::MatrixXd::Zero(2, 2), {true, true}, Eigen::VectorXd::Ones(2), {1.0, NAN}};
  project_homogeneity(j, p);
  EXPECT_NEAR(j(0, 0), 0.8, 1e-12);  // 1.4 -> 1: each entry moves by -0.2
  EXPECT_NEAR(j(0, 1), 0.2, 1e-12);
  EXPECT_NEAR(j(1, 0), 0.2, 1e-12);  // unconstrained row untouched
  EXPECT_NEAR(j(1, 1), 0.3, 1e-12);
}

TEST(Search, ProbesUnknownColumnsInTheFirstBatchAndReachesAnInteriorTarget) {
  // nu = 0.1 K^0.5 (stiffness ratio), UCS ∝ s; no prior for K: probed with the start
  std::vector<ParameterSpec> params{{"strength_scale", 1.0, 0.1, 10},
                                    {"stiffness_ratio", 1.0, 0.5, 4.0}};
  std::vector<TargetSpec> targets{{"ucs_mpa", 150, 0.03}, {"poisson_ratio", 0.15, 0.03}};
  PriorJacobian prior;
  prior.values = Eigen::MatrixXd::Zero(2, 2);
  prior.values(0, 0) = 1;
  prior.known = {true, false};
  std::vector<std::size_t> batch_sizes;
  BatchModel model = [&](const std::vector<std::vector<double>>& pts,
                         const std::vector<std::string>& roles) {
    batch_sizes.push_back(pts.size());
    if (batch_sizes.size() == 1) {
      EXPECT_EQ(roles.at(0), "start");
      EXPECT_EQ(roles.at(1), "probe");
    }
    std::vector<TargetValues> out;
    for (const auto& p : pts)
      out.push_back({100 * p[0] * (1 + 0.05 * std::log(p[1])), 0.1 * std::sqrt(p[1])});
    return out;
  };
  const auto r = search(params, targets, prior, model, SearchOptions{});
  EXPECT_EQ(r.status, Status::Converged) << r.message;
  EXPECT_EQ(batch_sizes.at(0), 2u);
  EXPECT_LE(r.converged_at, 5);
  EXPECT_NEAR(r.evaluations[static_cast<std::size_t>(r.best)].params[1], 2.25, 0.2);
}

TEST(Search, FixedModuliMakeTheModulusTargetUnreachableAndNamed) {
  // only the strength scale is free; E does not depend on it: E stays at 9.3 GPa
  std::vector<ParameterSpec> params{{"strength_scale", 0.5, 0.1, 10}};
  std::vector<TargetSpec> targets{{"ucs_mpa", 125, 0.05}, {"youngs_modulus_gpa", 18.6, 0.05}};
  PriorJacobian prior;
  prior.values = Eigen::MatrixXd::Zero(2, 1);
  prior.values(0, 0) = 1;
  prior.known = {true};
  BatchModel model = [](const std::vector<std::vector<double>>& pts,
                        const std::vector<std::string>&) {
    std::vector<TargetValues> out;
    for (const auto& p : pts) out.push_back({250 * p[0], 9.3 * (1 + 0.001 * p[0])});
    return out;
  };
  const auto r = search(params, targets, prior, model, SearchOptions{});
  EXPECT_EQ(r.status, Status::ConflictingTargets) << r.message;
  // the start already meets the UCS: the prior's "E does not move" is measured by one probe,
  // then the verdict
  EXPECT_EQ(r.evaluations.size(), 2u);
  EXPECT_EQ(r.evaluations.at(1).role, "probe");
  EXPECT_FALSE(r.analysis.unmet[0]);
  EXPECT_TRUE(r.analysis.unmet[1]);
  EXPECT_TRUE(r.analysis.uncontrolled[1]);
  EXPECT_NEAR(r.analysis.predicted_relative_errors[1], 9.3 / 18.6 - 1, 0.01);
  const std::string d = r.analysis.describe(params, targets);
  EXPECT_NE(d.find("youngs_modulus_gpa cannot be reached"), std::string::npos) << d;
  EXPECT_NE(d.find("-50."), std::string::npos) << d;
}

TEST(Search, AFixedStrengthRatioIsReportedAsAConflictBetweenBothTargets) {
  // UCS and tensile strength both ∝ s with UCS/T = 10, the targets ask for UCS/T = 5
  std::vector<ParameterSpec> params{{"strength_scale", 1.0, 0.1, 10},
                                    {"modulus_scale", 1.0, 0.1, 10}};
  std::vector<TargetSpec> targets{
      {"ucs_mpa", 125, 0.05}, {"tensile_mpa", 25, 0.05}, {"youngs_modulus_gpa", 18.6, 0.05}};
  PriorJacobian prior;
  prior.values = Eigen::MatrixXd::Zero(3, 2);
  prior.values(0, 0) = prior.values(1, 0) = prior.values(2, 1) = 1;
  prior.known = {true, true};
  BatchModel model = [](const std::vector<std::vector<double>>& pts,
                        const std::vector<std::string>&) {
    std::vector<TargetValues> out;
    for (const auto& p : pts) out.push_back({100 * p[0], 10 * p[0], 10 * p[1]});
    return out;
  };
  const auto r = search(params, targets, prior, model, SearchOptions{});
  EXPECT_EQ(r.status, Status::ConflictingTargets) << r.message;
  EXPECT_LE(r.evaluations.size(), 3u);
  EXPECT_TRUE(r.analysis.unmet[0]);
  EXPECT_TRUE(r.analysis.unmet[1]);
  EXPECT_FALSE(r.analysis.unmet[2]);
  // equal tolerances: the compromise splits the factor 2 evenly, sqrt(2) each way
  EXPECT_NEAR(r.analysis.predicted_relative_errors[0], std::sqrt(2.0) - 1, 1e-6);
  EXPECT_NEAR(r.analysis.predicted_relative_errors[1], 1 / std::sqrt(2.0) - 1, 1e-6);
  const std::string d = r.analysis.describe(params, targets);
  EXPECT_NE(d.find("targets ucs_mpa, tensile_mpa cannot be met together"), std::string::npos) << d;
}

TEST(Search, ATargetBeyondTheParameterBoundIsReportedWithTheBound) {
  // nu = 0.1 K^0.5 with K <= 4: nu <= 0.2, the target 0.45 is out of reach
  std::vector<ParameterSpec> params{{"stiffness_ratio", 2.5, 1.0, 4.0}};
  std::vector<TargetSpec> targets{{"poisson_ratio", 0.45, 0.05}};
  PriorJacobian prior{Eigen::MatrixXd::Zero(1, 1), {false}};
  BatchModel model = [](const std::vector<std::vector<double>>& pts,
                        const std::vector<std::string>&) {
    std::vector<TargetValues> out;
    for (const auto& p : pts) out.push_back({0.1 * std::sqrt(p[0])});
    return out;
  };
  const auto r = search(params, targets, prior, model, SearchOptions{});
  EXPECT_EQ(r.status, Status::ConflictingTargets) << r.message;
  EXPECT_TRUE(r.analysis.at_bound[0]);
  EXPECT_LE(r.evaluations.size(), 3u);  // the probe already shows the bound is too low
  const std::string d = r.analysis.describe(params, targets);
  EXPECT_NE(d.find("poisson_ratio cannot be reached within the parameter bounds"),
            std::string::npos)
      << d;
  EXPECT_NE(d.find("stiffness_ratio sit(s) on a bound"), std::string::npos) << d;
}

TEST(Search, AWrongPriorIsCorrectedByTheSecantUpdates) {
  // the prior says UCS ∝ s; the model has UCS ∝ s^0.5 — still converges
  std::vector<ParameterSpec> params{{"strength_scale", 1.0, 0.01, 100}};
  std::vector<TargetSpec> targets{{"ucs_mpa", 200, 0.02}};
  PriorJacobian prior{Eigen::MatrixXd::Ones(1, 1), {true}};
  BatchModel model = [](const std::vector<std::vector<double>>& pts,
                        const std::vector<std::string>&) {
    std::vector<TargetValues> out;
    for (const auto& p : pts) out.push_back({100 * std::sqrt(p[0])});
    return out;
  };
  SearchOptions opt;
  opt.sensitivity_probes = false;
  const auto r = search(params, targets, prior, model, opt);
  EXPECT_EQ(r.status, Status::Converged) << r.message;
  EXPECT_LE(r.converged_at, 4);
  EXPECT_NEAR(r.jacobian(0, 0), 0.5, 1e-9);  // the secant of a power law is exact in log space
  EXPECT_NE(r.sensitivity_source.find("secant"), std::string::npos);
}

TEST(Search, TheFallbackFindsTheTargetWhereTheSecantStepStalls) {
  // ln(y/t) = sign(u - 1.05) sqrt(|u - 1.05|): infinitely steep at the root, so secant
  // steps overshoot and stop paying; Nelder–Mead (NLopt) takes over and must finish
  std::vector<ParameterSpec> params{{"p", 1.0, std::exp(-2.0), std::exp(3.0)}};
  std::vector<TargetSpec> targets{{"y", 1.0, 0.01}};
  PriorJacobian prior{Eigen::MatrixXd::Ones(1, 1), {true}};
  BatchModel model = [](const std::vector<std::vector<double>>& pts,
                        const std::vector<std::string>&) {
    std::vector<TargetValues> out;
    for (const auto& p : pts) {
      const double d = std::log(p[0]) - 1.05;
      out.push_back({std::exp(std::copysign(std::sqrt(std::abs(d)), d))});
    }
    return out;
  };
  SearchOptions opt;
  opt.max_evaluations = 30;
  opt.sensitivity_probes = false;
  const auto r = search(params, targets, prior, model, opt);
  EXPECT_TRUE(r.used_fallback);
  EXPECT_EQ(r.status, Status::Converged) << r.message;
  const double u = std::log(r.evaluations[static_cast<std::size_t>(r.best)].params[0]);
  EXPECT_NEAR(u, 1.05, 1e-3);
  EXPECT_EQ(r.evaluations.back().role, "fallback");
}

TEST(Search, FailedSimulationsAreRecordedAndAvoided) {
  std::vector<ParameterSpec> params{{"strength_scale", 1.0, 0.1, 10}};
  std::vector<TargetSpec> targets{{"ucs_mpa", 300, 0.02}};
  PriorJacobian prior{Eigen::MatrixXd::Ones(1, 1), {true}};
  BatchModel model = [](const std::vector<std::vector<double>>& pts,
                        const std::vector<std::string>&) {
    std::vector<TargetValues> out;
    for (const auto& p : pts)  // the "simulation" fails above s = 2.5
      out.push_back({p[0] > 2.5 ? std::numeric_limits<double>::quiet_NaN() : 100 * p[0]});
    return out;
  };
  SearchOptions opt;
  opt.max_evaluations = 6;
  const auto r = search(params, targets, prior, model, opt);
  EXPECT_NE(r.status, Status::Converged);
  EXPECT_FALSE(r.evaluations.at(1).ok);  // the secant step to s = 3 failed and is on record
  EXPECT_LE(static_cast<int>(r.evaluations.size()), 6);
  EXPECT_LE(r.evaluations[static_cast<std::size_t>(r.best)].params[0], 2.5);
}

TEST(Search, BroydenUpdateSatisfiesTheSecantEquation) {
  Eigen::MatrixXd j = Eigen::MatrixXd::Identity(2, 2);
  const Eigen::Vector2d du(0.3, -0.1), drho(0.2, 0.05);
  broyden_update(j, du, drho);
  EXPECT_LT((j * du - drho).norm(), 1e-12);
}

TEST(Search, LinearAnalysisSolvesARankDeficientSystemWithMinimumNorm) {
  // two parameters with identical effect on one target: minimum-norm split
  Eigen::MatrixXd j(1, 2);
  j << 1.0, 1.0;
  Eigen::VectorXd rho(1);
  rho << -0.4;
  const std::vector<TargetSpec> t{{"y", 1.0, 0.05}};
  const auto a = analyse_linear_model(j, rho, t, Eigen::Vector2d(-1, -1), Eigen::Vector2d(1, 1));
  EXPECT_NEAR(a.log_step[0], 0.2, 1e-9);
  EXPECT_NEAR(a.log_step[1], 0.2, 1e-9);
  EXPECT_TRUE(a.feasible());
  EXPECT_EQ(a.rank, 1);
  // with the first parameter capped at +0.1 the second takes the rest
  const auto b = analyse_linear_model(j, rho, t, Eigen::Vector2d(-1, -1), Eigen::Vector2d(0.1, 1));
  EXPECT_NEAR(b.log_step[0], 0.1, 1e-9);
  EXPECT_NEAR(b.log_step[1], 0.3, 1e-9);
  EXPECT_TRUE(b.at_bound[0]);
}

}  // namespace
}  // namespace arenite::calibrate
