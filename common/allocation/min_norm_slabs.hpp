#pragma once
// Tie-break for the l-infinity allocation: among all thrusts with ||T||_inf <= cap, pick the one
// of least 2-norm. With T = t0 + N z (N orthonormal, t0 orthogonal to range(N)),
// ||T||_2^2 = ||t0||^2 + ||z||^2, so this is the strictly convex QP
//
//     minimise 1/2 ||z||^2   subject to   -cap <= t0_i + N_i z <= cap   (i = 1..rows)
//
// solved by a primal active-set method (Nocedal and Wright, Algorithm 16.3) started from a
// feasible z (the LP or QPSO answer), so every iterate is feasible and the objective never
// increases: stopping early is safe. The working set is factorised by Gram-Schmidt (A_W^T = Q R)
// from scratch at each iteration; sizes are at most kMaxThrusters, all storage is on the stack.
//
// Why: the l-infinity optimum is rarely unique. The simplex returns a vertex of the optimal face
// and QPSO a random point of it; on the default geometry both put arbitrary, opposite thrusts on
// the two vertical thrusters (a pitch couple the 4-DOF model does not see) whenever another
// thruster sets the maximum. The least-squares point of the face is unique and balanced.
#include "core/types.hpp"

namespace hov::alloc {

/// z: in, a feasible point (|t0_i + N_i z| <= cap); out, the minimiser (or the best iterate after
/// max_iterations). n_rowmajor: rows x k, row stride k. Returns the iterations used.
int min_norm_in_slabs(const double* t0, const double* n_rowmajor, int rows, int k, double cap, double* z,
                      int max_iterations = 200);

}  // namespace hov::alloc
