/* Build-time smoke test of the system Ipopt (run by build.rs).
 *
 * Creates, solves and frees   min (x - 1)^2   with  -10 <= x <= 10,
 * so that a header/library mismatch, a missing shared library or a broken
 * linear solver (MUMPS) is caught when the crate is built, not later. */
#include <stdio.h>
#include <IpStdCInterface.h>

static Bool eval_f(Index n, Number *x, Bool new_x, Number *obj, UserDataPtr u)
{
    (void)n; (void)new_x; (void)u;
    *obj = (x[0] - 1.0) * (x[0] - 1.0);
    return TRUE;
}

static Bool eval_grad_f(Index n, Number *x, Bool new_x, Number *grad, UserDataPtr u)
{
    (void)n; (void)new_x; (void)u;
    grad[0] = 2.0 * (x[0] - 1.0);
    return TRUE;
}

static Bool eval_g(Index n, Number *x, Bool new_x, Index m, Number *g, UserDataPtr u)
{
    (void)n; (void)x; (void)new_x; (void)m; (void)g; (void)u;
    return TRUE;
}

static Bool eval_jac_g(Index n, Number *x, Bool new_x, Index m, Index nele,
                       Index *iRow, Index *jCol, Number *values, UserDataPtr u)
{
    (void)n; (void)x; (void)new_x; (void)m; (void)nele;
    (void)iRow; (void)jCol; (void)values; (void)u;
    return TRUE;
}

static Bool eval_h(Index n, Number *x, Bool new_x, Number obj_factor, Index m,
                   Number *lambda, Bool new_lambda, Index nele, Index *iRow,
                   Index *jCol, Number *values, UserDataPtr u)
{
    (void)n; (void)x; (void)new_x; (void)m; (void)lambda; (void)new_lambda;
    (void)nele; (void)u;
    if (values == NULL) {
        iRow[0] = 0;
        jCol[0] = 0;
    } else {
        values[0] = 2.0 * obj_factor;
    }
    return TRUE;
}

int main(void)
{
    Number x_l[1] = {-10.0};
    Number x_u[1] = {10.0};
    Number x[1] = {5.0};
    Number obj = 0.0;
    IpoptProblem p = CreateIpoptProblem(1, x_l, x_u, 0, NULL, NULL, 0, 1, 0,
                                        eval_f, eval_g, eval_grad_f, eval_jac_g, eval_h);
    if (p == NULL) {
        fprintf(stderr, "CreateIpoptProblem returned NULL\n");
        return 2;
    }
    if (!AddIpoptIntOption(p, "print_level", 0)) {
        fprintf(stderr, "AddIpoptIntOption(print_level) failed\n");
        FreeIpoptProblem(p);
        return 3;
    }
    AddIpoptStrOption(p, "sb", "yes");
    /* Ignore an ipopt.opt in the working directory. */
    AddIpoptStrOption(p, "option_file_name", "");
    enum ApplicationReturnStatus status = IpoptSolve(p, x, NULL, &obj, NULL, NULL, NULL, NULL);
    FreeIpoptProblem(p);
    if (status != Solve_Succeeded || x[0] < 0.999 || x[0] > 1.001) {
        fprintf(stderr, "IpoptSolve: status %d, x = %g (expected 0 and 1)\n", (int)status, x[0]);
        return 4;
    }
    return 0;
}
