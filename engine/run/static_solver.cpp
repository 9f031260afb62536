// SPDX-License-Identifier: MIT
#include "engine/run/static_solver.h"

#include <cmath>

#include <Eigen/SparseCholesky>

namespace bp2d {

Eigen::Matrix<double, 6, 6> beam_element_stiffness(const Model& m, int b) {
  const double l = m.beam_length(b), a = m.beam_alpha(b), beta = m.beam_beta(b);
  const double c = m.beam_s(b) / (1.0 + beta);
  const double k1 = 12.0 * c / (l * l), k2 = 6.0 * c / l, k3 = (4.0 + beta) * c, k4 = (2.0 - beta) * c;
  Eigen::Matrix<double, 6, 6> k;  // local frame: x along the beam (Eq. 3-6)
  k << a, 0, 0, -a, 0, 0,
       0, k1, k2, 0, -k1, k2,
       0, k2, k3, 0, -k2, k4,
       -a, 0, 0, a, 0, 0,
       0, -k1, -k2, 0, k1, -k2,
       0, k2, k4, 0, -k2, k3;
  const double cs = m.beam_dx0(b) / l, sn = m.beam_dy0(b) / l;
  Eigen::Matrix<double, 6, 6> t = Eigen::Matrix<double, 6, 6>::Zero();
  for (int n = 0; n < 2; ++n) {
    t(3 * n, 3 * n) = cs;
    t(3 * n, 3 * n + 1) = sn;
    t(3 * n + 1, 3 * n) = -sn;
    t(3 * n + 1, 3 * n + 1) = cs;
    t(3 * n + 2, 3 * n + 2) = 1;
  }
  return t.transpose() * k * t;
}

Eigen::SparseMatrix<double> assemble_stiffness(const Model& m, const std::vector<BeamStatus>* status) {
  std::vector<Eigen::Triplet<double>> trip;
  trip.reserve(36 * static_cast<size_t>(m.nb()));
  for (int b = 0; b < m.nb(); ++b) {
    if (status && (*status)[b] != BeamStatus::intact) continue;
    const auto k = beam_element_stiffness(m, b);
    const int dofs[6] = {3 * m.b_i[b], 3 * m.b_i[b] + 1, 3 * m.b_i[b] + 2,
                         3 * m.b_j[b], 3 * m.b_j[b] + 1, 3 * m.b_j[b] + 2};
    for (int r = 0; r < 6; ++r)
      for (int c = 0; c < 6; ++c) trip.emplace_back(dofs[r], dofs[c], k(r, c));
  }
  Eigen::SparseMatrix<double> K(3 * m.np(), 3 * m.np());
  K.setFromTriplets(trip.begin(), trip.end());
  return K;
}

StaticProblem empty_problem(const Model& m) {
  return {std::vector<double>(3 * m.np(), 0.0), std::vector<double>(3 * m.np(), NAN)};
}

StaticSolution solve_static(const Model& m, const StaticProblem& p, const std::vector<BeamStatus>* status) {
  const Eigen::SparseMatrix<double> K = assemble_stiffness(m, status);
  const int n = 3 * m.np();
  std::vector<int> free_index(n, -1);
  int nf = 0;
  for (int d = 0; d < n; ++d)
    if (std::isnan(p.prescribed[d])) free_index[d] = nf++;
  Eigen::VectorXd up = Eigen::VectorXd::Zero(n);
  for (int d = 0; d < n; ++d)
    if (free_index[d] < 0) up[d] = p.prescribed[d];
  // K_ff u_f = f_f - K_fp u_p
  const Eigen::VectorXd kup = K * up;
  std::vector<Eigen::Triplet<double>> trip;
  for (int col = 0; col < K.outerSize(); ++col)
    for (Eigen::SparseMatrix<double>::InnerIterator it(K, col); it; ++it)
      if (free_index[it.row()] >= 0 && free_index[it.col()] >= 0)
        trip.emplace_back(free_index[it.row()], free_index[it.col()], it.value());
  Eigen::SparseMatrix<double> Kff(nf, nf);
  Kff.setFromTriplets(trip.begin(), trip.end());
  Eigen::VectorXd rhs(nf);
  for (int d = 0; d < n; ++d)
    if (free_index[d] >= 0) rhs[free_index[d]] = p.load[d] - kup[d];
  StaticSolution sol;
  Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> ldlt(Kff);
  if (ldlt.info() != Eigen::Success) return sol;
  const Eigen::VectorXd uf = ldlt.solve(rhs);
  if (ldlt.info() != Eigen::Success || !uf.allFinite()) return sol;
  Eigen::VectorXd u = up;
  for (int d = 0; d < n; ++d)
    if (free_index[d] >= 0) u[d] = uf[free_index[d]];
  const Eigen::VectorXd r = K * u;
  sol.u.assign(u.data(), u.data() + n);
  sol.reaction.resize(n);
  for (int d = 0; d < n; ++d) sol.reaction[d] = r[d] - p.load[d];
  // a mechanism shows as a solution that does not satisfy the free equations
  double worst = 0, scale = 1e-300;
  for (int d = 0; d < n; ++d) {
    scale = std::max(scale, std::abs(p.load[d]) + std::abs(kup[d]));
    if (free_index[d] >= 0) worst = std::max(worst, std::abs(sol.reaction[d]));
  }
  sol.ok = worst <= 1e-6 * scale;
  return sol;
}

}  // namespace bp2d
