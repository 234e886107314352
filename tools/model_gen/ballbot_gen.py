#!/usr/bin/python3
"""Derive the 3D ballbot model by Lagrange and generate its C++ code.

Usage (from the repository root):
  /usr/bin/python3 tools/model_gen/ballbot_gen.py [--output FILE] [--constants-output FILE]
The defaults are the committed files components/model/src/generated/ballbot_dynamics.hpp
and components/model/include/amc/model/generated/ballbot_constants.hpp; a ctest
regenerates both into the build tree and compares byte for byte.

Model (conventions fixed by the project, see components/model/README.md):
  generalized coordinates q = (phi_x, phi_y, theta_x, theta_y, theta_z)
  state x = [th_x dth_x th_y dth_y th_z dth_z phi_x dphi_x phi_y dphi_y]
  body orientation R = Rz(th_z) Ry(th_y) Rx(th_x)
  ball centre p_k = (r_k phi_y, -r_k phi_x, r_k)   (rolling without slip)
  ball angular velocity (dphi_x, dphi_y, 0) in world axes (ball yaw neglected)
  body CoM p_a = p_k + R (o_x, o_y, l), body inertia diag(I_ax, I_ay, I_az) about it in body axes
  wheel i at azimuth beta_i in {0, 120, 240} deg, zenith alpha:
    omega_i = (r_k / r_w) d_i^T (R^T omega_ball - omega_body),
    d_i = (-cos(alpha) cos(beta_i), -cos(alpha) sin(beta_i), sin(alpha))
  generalized forces Q = (d omega / d dq)^T tau  (virtual power)
  M(q) ddq = Q - h(q, dq)

Generated (all straight-line code after common-subexpression elimination):
  mass_matrix_and_rhs   M (5x5) and rhs = Q - h (5)
  derivatives        M, rhs, dM/dth_x, dM/dth_y, dM/dth_z, drhs/dq, drhs/ddq, drhs/dtau
                     (M and rhs do not depend on phi_x, phi_y: the generator asserts it)
  energy             kinetic + potential energy (potential zero at ground level)
  wheel_speeds        omega_1..3 (rad/s)
  mass_matrix_and_rhs_offset, derivatives_offset, energy_offset
                     the same with the body CoM offset (o_x, o_y) in the body's x-y plane
The functions without the suffix are the model with o_x = o_y = 0, derived
and generated as they were before the offset existed: a model with a zero
offset runs them and computes exactly what it did (the offset functions at
zero give the same values only to rounding, since CSE orders their
operations differently). The wheel speeds do not depend on the CoM.
The C++ side solves the 5x5 system with a fixed-size LLT and forms
  d ddq / dq = M^-1 (drhs/dq - dM/dq ddq), d ddq / ddq = M^-1 drhs/ddq, d ddq / dtau = M^-1 drhs/dtau.
"""


import sympy as sp

import codegen

codegen.ensure_deterministic_hashing()

# --- symbols ---------------------------------------------------------------
phx, phy, thx, thy, thz = sp.symbols("phi_x phi_y th_x th_y th_z", real=True)
dphx, dphy, dthx, dthy, dthz = sp.symbols("dphi_x dphi_y dth_x dth_y dth_z", real=True)
tau = sp.Matrix(sp.symbols("tau_1 tau_2 tau_3", real=True))
q = sp.Matrix([phx, phy, thx, thy, thz])
dq = sp.Matrix([dphx, dphy, dthx, dthy, dthz])

# Physical constants, filled by the C++ model from BallbotParameters.
CONSTANT_NAMES = ["r_k", "m_k", "I_k", "m_a", "l", "I_ax", "I_ay", "I_az", "r_w",
                  "cos_alpha", "sin_alpha", "g"]
r_k, m_k, I_k, m_a, l, I_ax, I_ay, I_az, r_w, ca, sa, g = sp.symbols(
    " ".join("c." + n for n in CONSTANT_NAMES), positive=True)
# The body CoM offset in body x and y (m), of either sign; only the *_offset functions read it.
OFFSET_NAMES = ["o_x", "o_y"]
o_x, o_y = sp.symbols(" ".join("c." + n for n in OFFSET_NAMES), real=True)
ANGLES = {thx, thy, thz}

# sin/cos of the body angles as plain symbols: computed once per call.
sx, cx, sy, cy, sz, cz = sp.symbols("s_x c_x s_y c_y s_z c_z", real=True)
TRIG = {sp.sin(thx): sx, sp.cos(thx): cx, sp.sin(thy): sy, sp.cos(thy): cy,
        sp.sin(thz): sz, sp.cos(thz): cz}
# Derivatives of the trig symbols with respect to the angles (chain rule by hand,
# so differentiation works on the compact trig-symbol expressions).
TRIG_DERIV = {thx: {sx: cx, cx: -sx}, thy: {sy: cy, cy: -sy}, thz: {sz: cz, cz: -sz}}


def d_dangle(expr, angle):
    """d expr / d angle for expressions in the trig symbols (no explicit angle)."""
    return sum((sp.diff(expr, s) * ds for s, ds in TRIG_DERIV[angle].items()), sp.S.Zero) \
        + sp.diff(expr, angle)


def d_dq(expr, coordinate):
    return d_dangle(expr, coordinate) if coordinate in TRIG_DERIV else sp.diff(expr, coordinate)


def pythagoras_reduced(expr):
    """expr, a polynomial in the trig symbols, with every cos^2 replaced by
    1 - sin^2 (so of degree at most 1 in each cosine): its remainder modulo
    s^2 + c^2 - 1 for each angle."""
    expr = sp.expand(expr)
    for c, s in [(cx, sx), (cy, sy), (cz, sz)]:
        poly = sp.Poly(expr, c)
        expr = sp.expand(sp.Add(*[coefficient * c**(k % 2) * (1 - s**2)**(k // 2)
                                  for (k,), coefficient in poly.terms()]))
    return expr


def rot_x(a):
    return sp.Matrix([[1, 0, 0], [0, sp.cos(a), -sp.sin(a)], [0, sp.sin(a), sp.cos(a)]])


def rot_y(a):
    return sp.Matrix([[sp.cos(a), 0, sp.sin(a)], [0, 1, 0], [-sp.sin(a), 0, sp.cos(a)]])


def rot_z(a):
    return sp.Matrix([[sp.cos(a), -sp.sin(a), 0], [sp.sin(a), sp.cos(a), 0], [0, 0, 1]])


def derive(offset):
    """The equations with the body CoM at R (o_x, o_y, l) (offset) or at R (0, 0, l)."""
    com_in_body = sp.Matrix([o_x, o_y, l]) if offset else sp.Matrix([0, 0, l])
    R = rot_z(thz) * rot_y(thy) * rot_x(thx)

    # Body angular velocity in body axes for Z-Y-X Euler angles.
    omega_body = sp.Matrix([dthx, 0, 0]) + rot_x(thx).T * sp.Matrix([0, dthy, 0]) \
        + (rot_y(thy) * rot_x(thx)).T * sp.Matrix([0, 0, dthz])
    # Check it against the definition [omega]_x = R^T dR/dt.
    dR = sum((R.diff(a) * da for a, da in zip([thx, thy, thz], [dthx, dthy, dthz])), sp.zeros(3, 3))
    skew = sp.simplify(R.T * dR)
    assert sp.simplify(sp.Matrix([skew[2, 1], skew[0, 2], skew[1, 0]]) - omega_body) == sp.zeros(3, 1)

    p_ball = sp.Matrix([r_k * phy, -r_k * phx, r_k])
    omega_ball = sp.Matrix([dphx, dphy, 0])
    p_body = p_ball + R * com_in_body
    v_ball = p_ball.jacobian(q) * dq
    v_body = p_body.jacobian(q) * dq

    inertia_body = sp.diag(I_ax, I_ay, I_az)
    T = (m_k * v_ball.dot(v_ball) + I_k * omega_ball.dot(omega_ball)
         + m_a * v_body.dot(v_body) + (omega_body.T * inertia_body * omega_body)[0]) / 2
    V = m_a * g * p_body[2] + m_k * g * r_k

    # Wheel speeds and their Jacobian w.r.t. dq (they are linear in dq).
    betas = [sp.S(0), 2 * sp.pi / 3, 4 * sp.pi / 3]
    D = sp.Matrix([[-ca * sp.cos(b), -ca * sp.sin(b), sa] for b in betas])
    omega_wheels = (r_k / r_w) * D * (R.T * omega_ball - omega_body)
    J_wheels = omega_wheels.jacobian(dq)
    Q = J_wheels.T * tau

    to_trig = lambda e: e.subs(TRIG)

    if offset:
        # Not trigsimp: on these entries it factors multivariate polynomials
        # (Wang's algorithm, from random evaluation points), which took from
        # seconds to many minutes from one run to the next. c^2 = 1 - s^2 is
        # all the entries need, and is exact and quick.
        M = sp.hessian(T, dq).applyfunc(lambda e: pythagoras_reduced(to_trig(sp.expand(e))))
        M = M.applyfunc(lambda e: sp.collect(e, [m_a, I_ax, I_ay, I_az, l, o_x, o_y]))
    else:
        M = sp.hessian(T, dq).applyfunc(lambda e: sp.trigsimp(sp.expand(e))).applyfunc(to_trig)
        M = M.applyfunc(lambda e: sp.collect(sp.expand(e), [m_a, I_ax, I_ay, I_az, l]))
    T_trig = sp.expand(to_trig(T))
    V_trig = to_trig(V)
    J_wheels = J_wheels.applyfunc(lambda e: sp.expand(to_trig(e)))
    Q = Q.applyfunc(lambda e: to_trig(e))
    omega_wheels = omega_wheels.applyfunc(lambda e: sp.expand(to_trig(e)))

    # No dependence on the ball angles (translation invariance); checked, then used.
    for e in list(M) + [V_trig]:
        assert sp.diff(e, phx) == 0 and sp.diff(e, phy) == 0

    # h = dM/dt dq - dT/dq + dV/dq
    dM = [M.applyfunc(lambda e, c=c: d_dq(e, c)) for c in q]
    Mdot = sum((dM[k] * dq[k] for k in range(5)), sp.zeros(5, 5))
    dT_dq = sp.Matrix([d_dq(T_trig, c) for c in q])
    dV_dq = sp.Matrix([d_dq(V_trig, c) for c in q])
    h = (Mdot * dq - dT_dq + dV_dq).applyfunc(sp.expand)
    rhs = (Q - h).applyfunc(sp.expand)
    for e in rhs:
        assert sp.diff(e, phx) == 0 and sp.diff(e, phy) == 0

    drhs_dq = sp.Matrix(5, 5, lambda i, j: d_dq(rhs[i], q[j]))
    drhs_ddq = rhs.jacobian(dq)
    drhs_dtau = rhs.jacobian(tau)
    assert sp.expand(drhs_dtau - J_wheels.T) == sp.zeros(5, 3)

    energy = T_trig + V_trig
    # Everything in the trig symbols: no angle left for the generated code to lack.
    for e in list(M) + list(rhs) + list(drhs_dq) + [energy] + list(omega_wheels):
        assert not e.free_symbols & ANGLES
    return dict(M=M, rhs=rhs, dM=dM, drhs_dq=drhs_dq, drhs_ddq=drhs_ddq, drhs_dtau=drhs_dtau,
                energy=energy, omega_wheels=omega_wheels)


# Locals the generated code may read; only those an output uses are declared.
PRELUDE = [("dth_x", "x[1]"), ("dth_y", "x[3]"), ("dth_z", "x[5]"),
           ("dphi_x", "x[7]"), ("dphi_y", "x[9]"),
           ("s_x", "std::sin(x[0])"), ("c_x", "std::cos(x[0])"),
           ("s_y", "std::sin(x[2])"), ("c_y", "std::cos(x[2])"),
           ("s_z", "std::sin(x[4])"), ("c_z", "std::cos(x[4])"),
           ("tau_1", "u[0]"), ("tau_2", "u[1]"), ("tau_3", "u[2]")]


def matrix_outputs(name, mat):
    return [("%s(%d, %d)" % (name, i, j), mat[i, j]) for i in range(mat.rows) for j in range(mat.cols)]


def vector_outputs(name, vec):
    return [("%s(%d)" % (name, i), vec[i]) for i in range(vec.rows)]


NAMESPACE = "amc::model::generated::ballbot"
DYNAMICS_PATH = "components/model/src/generated/ballbot_dynamics.hpp"
CONSTANTS_PATH = "components/model/include/amc/model/generated/ballbot_constants.hpp"


def generate():
    """Returns (dynamics header, constants header)."""
    d = derive(offset=False)
    d_offset = derive(offset=True)
    assert sp.expand(d_offset["omega_wheels"] - d["omega_wheels"]) == sp.zeros(3, 1)
    raw = [r_k, m_k, I_k, m_a, l, I_ax, I_ay, I_az, r_w, ca, sa, g]
    derived = codegen.DerivedConstants(raw)
    # Their own array, so the functions without the offset and their constants stay as they are.
    derived_offset = codegen.DerivedConstants(raw + [o_x, o_y], array="k_offset",
                                              filler="compute_offset_derived_constants")
    state_t = "const Eigen::Matrix<double, 10, 1>& x"
    input_t = "const Eigen::Matrix<double, 3, 1>& u"
    m55 = "Eigen::Matrix<double, 5, 5>&"
    m53 = "Eigen::Matrix<double, 5, 3>&"
    v5 = "Eigen::Matrix<double, 5, 1>&"

    def f_outputs(d):
        return matrix_outputs("M", d["M"]) + vector_outputs("rhs", d["rhs"])

    def deriv_outputs(d):
        return (f_outputs(d)
                + matrix_outputs("dM_dth_x", d["dM"][2])
                + matrix_outputs("dM_dth_y", d["dM"][3])
                + matrix_outputs("dM_dth_z", d["dM"][4])
                + matrix_outputs("drhs_dq", d["drhs_dq"])
                + matrix_outputs("drhs_ddq", d["drhs_ddq"])
                + matrix_outputs("drhs_dtau", d["drhs_dtau"]))

    # Sums of monomials in the rates and torques, coefficients collected over sin/cos.
    rates_and_torques = list(dq) + list(tau)
    trig = [sx, cx, sy, cy, sz, cz]
    shaped = lambda outs: [(lhs, codegen.monomial_form(e, rates_and_torques, trig)) for lhs, e in outs]

    def model_functions(d, derived, suffix):
        fn = lambda sig, outs, returns=None, generic=False: codegen.function_code(
            sig, shaped(outs), PRELUDE, derived, returns, generic)
        return [
            fn("template <class StateVector, class InputVector, class Matrix55, class Vector5>\n"
               "inline void mass_matrix_and_rhs%s(const Constants& c, const StateVector& x, const InputVector& u,\n"
               "                                Matrix55& M, Vector5& rhs)" % suffix, f_outputs(d), generic=True),
            fn("template <class StateVector, class InputVector, class Matrix55, class Vector5, class Matrix53>\n"
               "inline void derivatives%s(const Constants& c, const StateVector& x, const InputVector& u,\n"
               "                        Matrix55& M, Vector5& rhs, Matrix55& dM_dth_x, Matrix55& dM_dth_y,\n"
               "                        Matrix55& dM_dth_z, Matrix55& drhs_dq, Matrix55& drhs_ddq, Matrix53& drhs_dtau)"
               % suffix, deriv_outputs(d), generic=True),
            fn("inline double energy%s(const Constants& c, %s)" % (suffix, state_t),
               [("const double energy", d["energy"])], returns="energy"),
        ]

    parts = model_functions(d, derived, "")
    parts.append(codegen.function_code(
        "inline void wheel_speeds(const Constants& c, %s, Eigen::Matrix<double, 3, 1>& omega)" % state_t,
        shaped(vector_outputs("omega", d["omega_wheels"])), PRELUDE, derived))
    parts.insert(0, codegen.derived_function(derived))
    offset_parts = model_functions(d_offset, derived_offset, "_offset")
    parts.append("// The model with the body CoM offset (o_x, o_y): its constants, then its functions.\n"
                 + codegen.derived_function(derived_offset))
    parts += offset_parts

    header = """// GENERATED by tools/model_gen/ballbot_gen.py -- do not edit by hand.
// Regenerate: /usr/bin/python3 tools/model_gen/ballbot_gen.py  (writes this file and %(constants)s)
// Ballbot equations of motion M(q) ddq = Q(q, dq, tau) - h(q, dq), q = (phi_x, phi_y, th_x, th_y, th_z),
// read from the state x = [th_x dth_x th_y dth_y th_z dth_z phi_x dphi_x phi_y dphi_y], u = [tau_1 tau_2 tau_3].
// Matrices are in q order (rows: equations, columns: coordinates).
// The body CoM sits at R (0, 0, l) from the ball centre in the functions without a suffix, at R (o_x, o_y, l)
// in the *_offset ones (their constants: compute_offset_derived_constants); wheel_speeds serves both.
// mass_matrix_and_rhs and derivatives (and their *_offset) are templates over their argument types: Eigen matrices
// of double, or LaneMatrix (amc/model/lanes.hpp) for four evaluations at once, with the same operations.
#pragma once

#include <cmath>

#include <Eigen/Core>

#include "amc/model/generated/ballbot_constants.hpp"

namespace %(ns)s {

""" % dict(constants=CONSTANTS_PATH, ns=NAMESPACE)
    dynamics = header + "\n\n".join(parts) + "\n\n}  // namespace %s\n" % NAMESPACE
    constants = codegen.constants_header(
        "ballbot_gen.py", NAMESPACE, CONSTANT_NAMES + OFFSET_NAMES, derived,
        "Constants of the generated ballbot model (cos/sin of the wheel zenith angle alpha; o_x, o_y: the body CoM offset).",
        more_derived=[derived_offset])
    return dynamics, constants


def main():
    codegen.run_generator("ballbot_gen", __doc__.splitlines()[0], generate, DYNAMICS_PATH, CONSTANTS_PATH)


if __name__ == "__main__":
    main()
