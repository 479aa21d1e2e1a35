// The MGH problems (mgh.h) as a Ceres cost function and as a trinocular evaluate
// callback: shared by tests/test_lm_ceres.cc and bench/bench_lm.cc.
#ifndef TRN_TEST_MGH_CERES_H
#define TRN_TEST_MGH_CERES_H

#include <ceres/ceres.h>

extern "C" {
#include "trinocular.h"
}
#include "mgh.h"

class MghCost : public ceres::CostFunction {
  public:
    explicit MghCost(const mgh *p) : p_(p)
    {
        set_num_residuals(p->m);
        mutable_parameter_block_sizes()->push_back(p->n);
    }
    bool Evaluate(double const *const *x, double *r, double **J) const override
    {
        p_->f(x[0], r, J ? J[0] : nullptr);
        return true;
    }

  private:
    const mgh *p_;
};

inline trn_status mgh_evaluate(void *user, const double *x, double *r, double *J)
{
    static_cast<const mgh *>(user)->f(x, r, J);
    return TRN_OK;
}

// Solve MGH problem p from x (in: start, out: end) with Ceres' LM (DENSE_QR) and the
// given tolerances; the summary says how it ended.
inline void mgh_ceres_solve(const mgh *p, double *x, int max_iterations, double function_tolerance,
                            double gradient_tolerance, double parameter_tolerance, ceres::Solver::Summary *summary)
{
    ceres::Problem problem;
    problem.AddResidualBlock(new MghCost(p), nullptr, x);
    ceres::Solver::Options o;
    o.linear_solver_type = ceres::DENSE_QR;
    o.max_num_iterations = max_iterations;
    o.function_tolerance = function_tolerance;
    o.gradient_tolerance = gradient_tolerance;
    o.parameter_tolerance = parameter_tolerance;
    ceres::Solve(o, &problem, summary);
}

#endif
