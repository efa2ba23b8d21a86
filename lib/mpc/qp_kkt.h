// KKT check of a per-arm QP solution (lib/mpc/README.md, "KKT check"). Tolerances:
//   primal_residual  <= primal_tolerance_abs
//   dual_residual    <= dual_tolerance_abs + dual_tolerance_rel * dual_scale
//   complementarity  <= primal_tolerance_abs * multiplier_scale
//   (a multiplier y_r > 0 may only sit on an upper bound active to within the primal tolerance,
//    y_r < 0 only on an active lower bound).
#pragma once

#include <Eigen/Core>

#include "mpc/mpc_config.h"
#include "mpc/qp_problem.h"
#include "mpc/qp_structure.h"

namespace slb::mpc {

/// Buffers of the check, sized once.
struct KktWorkspace {
  Eigen::VectorXd ax, px, aty, work;
  void Resize(const QpStructure& s) {
    ax.resize(s.num_constraints());
    work.resize(s.num_constraints());
    px.resize(s.num_variables());
    aty.resize(s.num_variables());
  }
};

/// Evaluates the residuals of (x, y) for `qp` (P x from the dense P when present, else from the
/// Kronecker factors; never from the solver's factorisation); allocates nothing when `ws` is sized.
KktReport CheckKkt(const QpStructure& s, const ArmQp& qp, const Eigen::VectorXd& x,
                   const Eigen::VectorXd& y, const SolverSettings& settings, KktWorkspace* ws);

}  // namespace slb::mpc
