// SPDX-License-Identifier: MIT
// Linear static equilibrium of the intact beam lattice, K u = f, with prescribed degrees of
// freedom. It is the exact elastic answer that the explicit dynamic solver approaches, and the
// reference of the tests (Timoshenko cantilever, lattice moduli). 3 DOF per particle: x, y, theta.
#pragma once

#include <vector>

#include <Eigen/Dense>
#include <Eigen/Sparse>

#include "engine/core/model.h"
#include "engine/core/state.h"

namespace bp2d {

// Global 6x6 stiffness of beam b at rest, DOFs (x_i, y_i, theta_i, x_j, y_j, theta_j):
// the linearisation of Eq. 3-6 rotated into the beam's direction.
Eigen::Matrix<double, 6, 6> beam_element_stiffness(const Model& m, int b);

// Sum over intact beams (all beams when status is null).
Eigen::SparseMatrix<double> assemble_stiffness(const Model& m, const std::vector<BeamStatus>* status = nullptr);

struct StaticProblem {
  std::vector<double> load;        // external force per DOF (3 np) [N], [N m]
  std::vector<double> prescribed;  // prescribed value per DOF, NaN where free [m], [rad]
};

StaticProblem empty_problem(const Model& m);

struct StaticSolution {
  std::vector<double> u;           // displacement per DOF (3 np)
  std::vector<double> reaction;    // K u - load per DOF: the support force at prescribed DOFs
  bool ok = false;                 // false if the free system is singular (a mechanism)
};

StaticSolution solve_static(const Model& m, const StaticProblem& p,
                            const std::vector<BeamStatus>* status = nullptr);

}  // namespace bp2d
