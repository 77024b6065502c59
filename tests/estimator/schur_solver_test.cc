// SchurSolver against ceres::Solve (DENSE_SCHUR, Levenberg-Marquardt) on the
// same problems: a visual-inertial window of the estimator's factor graph
// (IMU, reprojection with a robust loss, depth priors, non-holonomic factors,
// a state prior; then with a marginalisation prior) step by step, landmarks that a residual shares (kept
// dense), bounds (left to Ceres), and a cost that cannot be evaluated past a
// point (the step is rejected, as in Ceres).
#include "avslam/estimator/schur_solver.h"

#include <ceres/ceres.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include "avslam/core/marginalization.h"
#include "avslam/estimator/factor_graph.h"
#include "support/vi_window.h"

namespace avslam {
namespace {

using test::MakeWindow;
using test::Window;

// The window with every state and landmark moved off its value (the same
// way for the same seed).
void Perturb(Window* w, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> n01(0.0, 1.0);
  for (size_t i = 1; i < w->graph.keyframes.size(); ++i) {
    GraphKeyframe* k = w->graph.keyframes[i].get();
    for (int j = 4; j < 7; ++j) k->pose[j] += 0.2 * n01(rng);
    for (int j = 0; j < 3; ++j) k->pose[j] += 0.01 * n01(rng);
    const double n = std::sqrt(k->pose[0] * k->pose[0] + k->pose[1] * k->pose[1] + k->pose[2] * k->pose[2] +
                               k->pose[3] * k->pose[3]);
    for (int j = 0; j < 4; ++j) k->pose[j] /= n;
    for (int j = 0; j < 3; ++j) k->vel[j] += 0.1 * n01(rng);
  }
  for (auto& [key, lm] : w->graph.landmarks) lm->inv_depth *= 1.0 + 0.1 * n01(rng);
}

// Every value of the window, in a fixed order.
std::vector<double> Values(const Window& w) {
  std::vector<double> v;
  for (const auto& k : w.graph.keyframes) {
    v.insert(v.end(), k->pose.begin(), k->pose.end());
    v.insert(v.end(), k->vel.begin(), k->vel.end());
    v.insert(v.end(), k->bias.begin(), k->bias.end());
  }
  for (const auto& [key, lm] : w.graph.landmarks) v.push_back(lm->inv_depth);
  return v;
}

struct Solved {
  WindowSolveResult result;
  std::vector<double> values;
};

// Marginalises the window's first keyframe and the landmarks it hosts (as
// the estimator's window does when it slides): the rest is then solved from
// bo->first = 1 with the prior.
void MarginalizeFirst(Window* w, BuildOptions* bo) {
  ceres::Problem::Options po;
  po.manifold_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  ceres::Problem problem(po);
  BuildProblem(w->graph, w->config, w->calib, BuildOptions(), &problem);
  GraphKeyframe* k0 = w->graph.keyframes[0].get();
  std::vector<double*> blocks = {k0->pose.data(), k0->vel.data(), k0->bias.data()};
  for (auto& [key, lm] : w->graph.landmarks)
    if (lm->host_id == k0->id && problem.HasParameterBlock(&lm->inv_depth)) blocks.push_back(&lm->inv_depth);
  MarginalizationOptions mo;
  mo.skip_failed_residuals = true;
  Marginalizer m(mo);
  m.AddFromProblem(problem, blocks);
  auto prior = std::make_shared<LinearizedPrior>();
  ASSERT_TRUE(m.Marginalize(prior.get()));
  ASSERT_GT(prior->Rank(), 30);
  for (auto& [key, lm] : w->graph.landmarks)
    if (lm->host_id == k0->id) lm->retired = true;
  bo->first = 1;
  bo->marginalization_prior = prior;
}

Solved SolveWith(const std::string& solver, int max_iterations, bool with_marginalization_prior = false) {
  Window w;
  MakeWindow(&w);
  Perturb(&w, 7);
  w.config.solver.window_solver = solver;
  w.config.solver.max_iterations = max_iterations;
  w.config.solver.max_time_s = 100.0;
  BuildOptions bo;
  if (with_marginalization_prior) MarginalizeFirst(&w, &bo);
  ceres::Problem::Options po;
  po.manifold_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  ceres::Problem problem(po);
  const BuildResult br = BuildProblem(w.graph, w.config, w.calib, bo, &problem);
  EXPECT_GT(br.reprojection_residuals, 100);
  EXPECT_GT(br.imu_factors, 0);
  EXPECT_GT(br.depth_residuals, 0);
  Solved s;
  s.result = SolveWindow(w.config.solver, br.landmarks > 0, &problem);
  s.values = Values(w);
  return s;
}

double MaxAbsDiff(const std::vector<double>& a, const std::vector<double>& b) {
  EXPECT_EQ(a.size(), b.size());
  double m = 0.0;
  for (size_t i = 0; i < a.size() && i < b.size(); ++i) m = std::max(m, std::abs(a[i] - b[i]));
  return m;
}

// Final costs agree to 1e-8 relative, plus the rounding of the first
// step's residuals: with the default trust region (1e8) one step takes the
// cost from 2.4e8 to 3.9e4, and the two solvers' linear algebra then differs
// by ~1e-11 of the initial cost (3e-3 of 3.9e4).
double CostTolerance(const WindowSolveResult& r) { return 1e-8 * r.final_cost + 1e-10 * r.initial_cost; }

TEST(SchurSolver, SameIteratesAsCeresOnAViWindow) {
  for (const int it : {1, 2, 3, 8, 100}) {
    const Solved ours = SolveWith("schur", it), ceres = SolveWith("ceres", it);
    ASSERT_TRUE(ours.result.schur);
    ASSERT_FALSE(ceres.result.schur);
    EXPECT_TRUE(ours.result.usable);
    EXPECT_EQ(ours.result.iterations, ceres.result.iterations) << it;
    EXPECT_NEAR(ours.result.initial_cost, ceres.result.initial_cost, 1e-9 * ceres.result.initial_cost);
    EXPECT_NEAR(ours.result.final_cost, ceres.result.final_cost, CostTolerance(ceres.result)) << it;
    EXPECT_LT(ours.result.final_cost, 0.5 * ours.result.initial_cost) << it;  // the solve did work
    EXPECT_LT(MaxAbsDiff(ours.values, ceres.values), 1e-7) << it;
    std::cout << it << " iterations (" << ours.result.iterations << " taken): cost " << ours.result.initial_cost
              << " -> " << ours.result.final_cost << " (Ceres " << ceres.result.final_cost << "), max |dx| "
              << MaxAbsDiff(ours.values, ceres.values) << "\n";
  }
}

// With a marginalisation prior (a dense factor on most of the window, whose
// J^T J SchurSolver forms once per solve: constant first-estimate Jacobians)
// and the reprojections evaluated through TangentCostFunction.
TEST(SchurSolver, SameIteratesAsCeresWithAMarginalizationPrior) {
  for (const int it : {1, 3, 8, 100}) {
    const Solved ours = SolveWith("schur", it, true), ceres = SolveWith("ceres", it, true);
    ASSERT_TRUE(ours.result.schur);
    EXPECT_TRUE(ours.result.usable);
    EXPECT_EQ(ours.result.iterations, ceres.result.iterations) << it;
    EXPECT_NEAR(ours.result.final_cost, ceres.result.final_cost, CostTolerance(ceres.result)) << it;
    EXPECT_LT(ours.result.final_cost, 0.5 * ours.result.initial_cost) << it;
    EXPECT_LT(MaxAbsDiff(ours.values, ceres.values), 1e-7) << it;
  }
}

TEST(SchurSolver, TakesTangentJacobiansWhereTheFactorGivesThem) {
  Window w;
  MakeWindow(&w);
  BuildOptions bo;
  MarginalizeFirst(&w, &bo);
  ceres::Problem::Options po;
  po.manifold_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  ceres::Problem problem(po);
  const BuildResult br = BuildProblem(w.graph, w.config, w.calib, bo, &problem);
  SchurSolver s;
  ASSERT_TRUE(s.FromProblem(problem, [](const double*) { return false; }));
  // Every reprojection (AnalyticReprojectionFactor) and the prior; not the
  // IMU, depth-prior or non-holonomic factors.
  EXPECT_EQ(s.NumTangentResidualBlocks(), br.reprojection_residuals + 1);
  EXPECT_LT(s.NumTangentResidualBlocks(), s.NumResidualBlocks());
}

// r = (x - 10) for x <= limit; past it the cost cannot be evaluated.
struct Walled final : ceres::SizedCostFunction<1, 1> {
  double limit;
  explicit Walled(double l) : limit(l) {}
  bool Evaluate(double const* const* p, double* r, double** J) const override {
    if (p[0][0] > limit) return false;
    r[0] = p[0][0] - 10.0;
    if (J && J[0]) J[0][0] = 1.0;
    return true;
  }
};

// r = (x - 10) everywhere; its Jacobian cannot be evaluated past `limit`.
struct JacobianWalled final : ceres::SizedCostFunction<1, 1> {
  double limit;
  explicit JacobianWalled(double l) : limit(l) {}
  bool Evaluate(double const* const* p, double* r, double** J) const override {
    r[0] = p[0][0] - 10.0;
    if (J && J[0]) {
      if (p[0][0] > limit) return false;
      J[0][0] = 1.0;
    }
    return true;
  }
};

// A scalar pair tied to one point-like block: the second residual touches
// two size-1 blocks, so both stay dense.
struct Difference final : ceres::SizedCostFunction<1, 1, 1> {
  bool Evaluate(double const* const* p, double* r, double** J) const override {
    r[0] = 3.0 * (p[0][0] - p[1][0]) - 1.0;
    if (J && J[0]) J[0][0] = 3.0;
    if (J && J[1]) J[1][0] = -3.0;
    return true;
  }
};

struct Square final : ceres::SizedCostFunction<1, 1> {
  double target;
  explicit Square(double t) : target(t) {}
  bool Evaluate(double const* const* p, double* r, double** J) const override {
    r[0] = p[0][0] * p[0][0] - target;
    if (J && J[0]) J[0][0] = 2.0 * p[0][0];
    return true;
  }
};

ceres::Solver::Options CeresLm(int max_iterations) {
  ceres::Solver::Options so;
  so.linear_solver_type = ceres::DENSE_SCHUR;
  so.max_num_iterations = max_iterations;
  so.logging_type = ceres::SILENT;
  return so;
}

SchurSolverOptions OursLm(int max_iterations) {
  SchurSolverOptions o;
  o.max_iterations = max_iterations;
  return o;
}

TEST(SchurSolver, FailedCandidateIsRejectedAsInCeres) {
  double a = 0.0, b = 0.0;
  ceres::Problem pa, pb;
  pa.AddResidualBlock(new Walled(4.0), nullptr, &a);
  pb.AddResidualBlock(new Walled(4.0), nullptr, &b);
  // Another block so that Ceres' Schur solver has something to eliminate.
  double ea = 1.0, eb = 1.0;
  pa.AddResidualBlock(new Square(2.0), nullptr, &ea);
  pb.AddResidualBlock(new Square(2.0), nullptr, &eb);
  ceres::Solver::Summary sum;
  ceres::Solve(CeresLm(50), &pa, &sum);
  SchurSolver s;
  ASSERT_TRUE(s.FromProblem(pb, [&eb](const double* x) { return x == &eb; }));
  EXPECT_EQ(s.NumPointBlocks(), 1);
  EXPECT_EQ(s.NumDenseColumns(), 1);
  const SchurSolverSummary ours = s.Solve(OursLm(50));
  EXPECT_TRUE(ours.usable);
  EXPECT_GT(sum.num_unsuccessful_steps, 0);  // the wall was hit
  EXPECT_NEAR(b, a, 1e-9);
  EXPECT_LE(b, 4.0);
  EXPECT_GT(b, 3.0);  // it moved up to the wall
  EXPECT_NEAR(eb, ea, 1e-9);
  EXPECT_EQ(ours.iterations, static_cast<int>(sum.iterations.size()) - 1);
  std::cout << "walled: x " << b << " (Ceres " << a << "), " << ours.iterations << " steps, "
            << ours.iterations - ours.successful << " rejected\n";
}

TEST(SchurSolver, JacobianFailureAtTheAcceptedPointFailsAsInCeres) {
  // The first step reaches x = 10 with a finite cost there, so both accept
  // it; its Jacobian cannot be evaluated, so the solve fails and the value
  // is left at its start.
  for (const bool ours : {true, false}) {
    double x = 0.0, e = 1.0;
    ceres::Problem problem;
    problem.AddResidualBlock(new JacobianWalled(5.0), nullptr, &x);
    problem.AddResidualBlock(new Square(2.0), nullptr, &e);  // for Ceres' Schur solver to eliminate
    bool usable = true;
    if (ours) {
      SchurSolver s;
      ASSERT_TRUE(s.FromProblem(problem, [&e](const double* p) { return p == &e; }));
      const SchurSolverSummary sum = s.Solve(OursLm(10));
      usable = sum.usable;
      EXPECT_EQ(sum.message, "a Jacobian failed to evaluate at the accepted point");
    } else {
      ceres::Solver::Summary sum;
      ceres::Solve(CeresLm(10), &problem, &sum);
      usable = sum.IsSolutionUsable();
    }
    EXPECT_FALSE(usable) << (ours ? "SchurSolver" : "Ceres");
    EXPECT_EQ(x, 0.0) << (ours ? "SchurSolver" : "Ceres");
    EXPECT_EQ(e, 1.0) << (ours ? "SchurSolver" : "Ceres");
  }
}

TEST(SchurSolver, PointsThatShareAResidualStayDense) {
  double x[3] = {0.5, 2.0, 0.3}, y[3] = {0.5, 2.0, 0.3};
  ceres::Problem pa, pb;
  for (ceres::Problem* p : {&pa, &pb}) {
    double* v = p == &pa ? x : y;
    p->AddResidualBlock(new Square(2.0), nullptr, &v[0]);
    p->AddResidualBlock(new Square(5.0), nullptr, &v[1]);
    p->AddResidualBlock(new Square(1.0), nullptr, &v[2]);
    p->AddResidualBlock(new Difference, nullptr, &v[0], &v[1]);  // ties the first two
  }
  SchurSolver s;
  ASSERT_TRUE(s.FromProblem(pb, [](const double*) { return true; }));
  EXPECT_EQ(s.NumPointBlocks(), 1);   // only the third
  EXPECT_EQ(s.NumDenseColumns(), 2);  // the tied pair
  const SchurSolverSummary ours = s.Solve(OursLm(50));
  ceres::Solver::Summary sum;
  ceres::Solve(CeresLm(50), &pa, &sum);
  EXPECT_TRUE(ours.usable);
  EXPECT_NEAR(ours.final_cost, sum.final_cost, 1e-9 * sum.final_cost + 1e-15);
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(y[i], x[i], 1e-8) << i;
}

TEST(SchurSolver, BoundsAreLeftToCeres) {
  double x = 1.0;
  ceres::Problem p;
  p.AddResidualBlock(new Square(2.0), nullptr, &x);
  p.SetParameterLowerBound(&x, 0, 0.5);
  SchurSolver s;
  EXPECT_FALSE(s.FromProblem(p, [](const double*) { return true; }));
  EXPECT_EQ(s.NumResidualBlocks(), 0);
  // SolveWindow then runs ceres::Solve.
  SolverConfig c;
  const WindowSolveResult r = SolveWindow(c, true, &p);
  EXPECT_FALSE(r.schur);
  EXPECT_NEAR(x, std::sqrt(2.0), 1e-6);
}

}  // namespace
}  // namespace avslam
