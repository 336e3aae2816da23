"""The blade-element section loop (eqs. 1-9 over the sections) as vectorisable C, emitted from the core.

casadi's code generator writes one function call per blade element: a rate evaluation of the descent
makes 20 such calls, each a chain of scalar operations (atan2, log, three floors, eight table reads)
that the compiler cannot spread over the SIMD lanes of the CPU.  Here the same element is written as
the body of one loop over the sections, so that an optimising compiler vectorises it (``#pragma omp
simd``; with glibc's libmvec on x86-64 the atan2 and log calls become its vector variants,
:mod:`.library` says when).

Nothing of the physics is restated: :func:`autorotation.physics.rotor.blade_element_loads` is called
once with casadi SX symbols, its polar lookup callback capturing (alpha, Re) and handing back symbols
for (Cl, Cd); the loop body is then the instruction lists of four casadi SX functions, emitted
operation by operation in casadi's order (:func:`emit`):

1. kinematics: (U_P, omega, theta, rho, mu, c, x) -> (alpha, Re)            (eqs. 1-5)
2. polar cell: (alpha, Re) -> (base index, fx, fy, j)   :func:`.expressions.polar_cell`, the cell
   :meth:`.expressions.KernelBuilder.polar_fn` reads
3. the eight corner reads of the polar table (bounds-checked like casadi's indexed read: NaN outside,
   offsets :func:`.expressions.corner_offset`), then bilinear (Cl, Cd)
   (:func:`.expressions.bilinear_coefficient`)
4. loads: (U_P, omega, rho, N_b, c, x, dx, Cl, Cd) -> (dT, dQ)            (eqs. 6-9)

and, for the full element, the stall lookup (:func:`.expressions.stall_angle_from` on the critical
angles of the Re cell, as :meth:`.expressions.KernelBuilder.stall_angle`) and ``rotor.stalled_span``.  The per-element casadi functions (``arx_element``, ``arx_element_loads``)
stay in the kernel as the reference the tests compare this loop against (``ar_rotor_thrust_torque``
takes them when ``ArWork.reference_sections`` is set): without vector math both give the same bits,
with libmvec the terms differ by a few ulp (its atan2 and log are within 4 ulp of libm's).
"""
from __future__ import annotations

import math

from ..physics import rotor as _rotor
from ..physics.backend import CASADI
from ..physics.polars import Polar, default_polar
from .expressions import CORNERS, bilinear_coefficient, corner_offset, polar_cell, stall_angle_from

# casadi SX operation -> C (``a``, ``b``: the operands); the loop body is plain C99 on doubles
_UNARY = {"OP_ASSIGN": "{a}", "OP_NEG": "(-{a})", "OP_EXP": "exp({a})", "OP_LOG": "log({a})",
          "OP_SQRT": "sqrt({a})", "OP_SQ": "({a}*{a})", "OP_TWICE": "(2.*{a})", "OP_SIN": "sin({a})",
          "OP_COS": "cos({a})", "OP_TAN": "tan({a})", "OP_ASIN": "asin({a})", "OP_ACOS": "acos({a})",
          "OP_ATAN": "atan({a})", "OP_FLOOR": "floor({a})", "OP_CEIL": "ceil({a})",
          "OP_FABS": "fabs({a})", "OP_INV": "(1./{a})", "OP_NOT": "(!{a})",
          "OP_SIGN": "AR_SIGN({a})", "OP_ERF": "erf({a})", "OP_TANH": "tanh({a})",
          "OP_SINH": "sinh({a})", "OP_COSH": "cosh({a})", "OP_LOG1P": "log1p({a})",
          "OP_EXPM1": "expm1({a})"}
_BINARY = {"OP_ADD": "({a}+{b})", "OP_SUB": "({a}-{b})", "OP_MUL": "({a}*{b})", "OP_DIV": "({a}/{b})",
           "OP_POW": "pow({a},{b})", "OP_CONSTPOW": "pow({a},{b})", "OP_ATAN2": "atan2({a},{b})",
           "OP_LT": "({a}<{b})", "OP_LE": "({a}<={b})", "OP_EQ": "({a}=={b})", "OP_NE": "({a}!={b})",
           "OP_AND": "({a}&&{b})", "OP_OR": "({a}||{b})", "OP_IF_ELSE_ZERO": "({a}?{b}:0.)",
           # C's fmin/fmax (what casadi's generated code calls), as comparisons the compiler can
           # vectorise: a NaN operand yields the other one
           "OP_FMIN": "AR_FMIN({a},{b})", "OP_FMAX": "AR_FMAX({a},{b})",
           "OP_COPYSIGN": "copysign({a},{b})", "OP_FMOD": "fmod({a},{b})", "OP_HYPOT": "hypot({a},{b})"}


def _c_float(v: float) -> str:
    if math.isnan(v):
        return "NAN"
    if math.isinf(v):
        return "INFINITY" if v > 0 else "(-INFINITY)"
    s = repr(float(v))  # shortest round trip: C's strtod reads back the same double
    return f"({s})" if s.startswith("-") else s


def emit(f, inputs, outputs, tag: str) -> list[str]:
    """C statements evaluating the casadi SX function ``f`` (scalar inputs and outputs) in casadi's
    instruction order: ``inputs`` are C expressions for f's inputs, ``outputs`` the C lvalues its
    outputs are assigned to; the work variables are ``double <tag><k>``."""
    names = _op_names()
    if len(inputs) != f.n_in() or len(outputs) != f.n_out():
        raise ValueError(f"{f.name()}: {f.n_in()} inputs / {f.n_out()} outputs expected")
    if any(f.nnz_in(i) != 1 for i in range(f.n_in())) or any(f.nnz_out(i) != 1 for i in range(f.n_out())):
        raise ValueError(f"{f.name()}: scalar inputs and outputs only")
    w = lambda k: f"{tag}{k}"
    used = sorted({k for i in range(f.n_instructions()) if names[f.instruction_id(i)] != "OP_OUTPUT"
                   for k in f.instruction_output(i)})
    lines = [f"double {', '.join(w(k) for k in used)};"] if used else []
    for i in range(f.n_instructions()):
        op = names[f.instruction_id(i)]
        ins, outs = f.instruction_input(i), f.instruction_output(i)
        if op == "OP_INPUT":
            lines.append(f"{w(outs[0])} = {inputs[ins[0]]};")
        elif op == "OP_OUTPUT":
            lines.append(f"{outputs[outs[0]]} = {w(ins[0])};")
        elif op == "OP_CONST":
            lines.append(f"{w(outs[0])} = {_c_float(f.instruction_constant(i))};")
        elif op in _UNARY:
            lines.append(f"{w(outs[0])} = {_UNARY[op].format(a=w(ins[0]))};")
        elif op in _BINARY:
            lines.append(f"{w(outs[0])} = {_BINARY[op].format(a=w(ins[0]), b=w(ins[1]))};")
        else:
            raise NotImplementedError(f"{f.name()}: casadi operation {op} has no C form here")
    return lines


class SectionLoopBuilder:
    """The casadi SX functions of the loop body (module docstring) for one polar database."""

    def __init__(self, polar: Polar | None = None):
        import casadi as ca

        self.ca = ca
        self.polar = polar if polar is not None else default_polar()
        sym = ca.SX.sym
        (self.U_P, self.omega, self.theta, self.rho, self.mu, self.nb, self.chord, self.x,
         self.dx) = (sym(n) for n in ("U_P", "omega", "theta", "rho", "mu", "nb", "chord", "x", "dx"))
        self.cl, self.cd = sym("cl"), sym("cd")
        captured = {}

        def polar_fn(alpha, Re):  # the lookup is emitted separately (blocks 2-3)
            captured["alpha"], captured["Re"] = alpha, Re
            return self.cl, self.cd

        self.e = _rotor.blade_element_loads(self.U_P, self.omega, self.theta, self.rho, self.mu, self.nb,
                                            self.chord, self.x, self.dx, polar_fn, CASADI)
        self.alpha, self.Re = captured["alpha"], captured["Re"]

    def kinematics(self):
        return self.ca.Function("kinematics", [self.U_P, self.omega, self.theta, self.rho, self.mu,
                                               self.chord, self.x], [self.alpha, self.Re])

    def cell(self):
        """(alpha, Re) -> (base, fx, fy, j): .expressions.polar_cell, the cell KernelBuilder.polar_fn reads."""
        ca = self.ca
        alpha, Re = ca.SX.sym("alpha"), ca.SX.sym("Re")
        return ca.Function("cell", [alpha, Re], list(polar_cell(self.polar, alpha, Re)))

    def corner_offsets(self):
        """Offsets from the cell's base index of the corners (CORNERS order) of Cl and of Cd."""
        return [[corner_offset(self.polar, di, dj, k) for di, dj in CORNERS] for k in (0.0, 1.0)]

    def bilinear(self):
        ca = self.ca
        g = [[ca.SX.sym(f"g{k}{c}") for c in range(4)] for k in range(2)]
        fx, fy = ca.SX.sym("fx"), ca.SX.sym("fy")
        cl, cd = (bilinear_coefficient(g[k], fx, fy) for k in range(2))
        return ca.Function("bilinear", g[0] + g[1] + [fx, fy], [cl, cd])

    def loads(self):
        return self.ca.Function("loads", [self.U_P, self.omega, self.rho, self.nb, self.chord, self.x,
                                          self.dx, self.cl, self.cd], [self.e["dT"], self.e["dQ"]])

    def stall(self):
        """(alpha, a_j, a_j+1, fy, dx) -> stalled span: KernelBuilder.stall_angle + rotor.stalled_span."""
        ca = self.ca
        alpha, a0, a1, fy, dx = (ca.SX.sym(n) for n in ("alpha", "a0", "a1", "fy", "dx"))
        stall = stall_angle_from(a0, a1, fy)
        return ca.Function("stall", [alpha, a0, a1, fy, dx], [_rotor.stalled_span(alpha, stall, dx, CASADI)])


    def blocks(self):
        """The loop body's SX functions, in emission order (the stall block only in ar_sections_element)."""
        return [self.kinematics(), self.cell(), self.bilinear(), self.loads(), self.stall()]

    def operation_counts(self) -> tuple[dict, int]:
        """({casadi operation: count}, table reads) of one full element of the loop (the physical
        floor estimate of build_tools/benchmark_descent.py)."""
        names = _op_names()
        ops = {}
        for f in self.blocks():
            for i in range(f.n_instructions()):
                op = names[f.instruction_id(i)]
                if op not in ("OP_INPUT", "OP_OUTPUT", "OP_CONST"):
                    ops[op] = ops.get(op, 0) + 1
        return ops, sum(len(o) for o in self.corner_offsets()) + 2  # + the two stall angles


def _op_names() -> dict:
    import casadi as ca

    return {getattr(ca, n): n for n in dir(ca) if n.startswith("OP_")}


_ARGS = ("int n, double U_P, double omega, double theta, double rho, double mu, double nb, double chord, "
         "double root_cutout, double dx, const double *restrict polar")


def _body(b: SectionLoopBuilder, full: bool) -> list[str]:
    body = ["/* RotorGeometry.x_m: section mid-points r_root + (j + 1/2) dx */",
            "const double x = root_cutout + ((double)j + 0.5) * dx;",
            "double alpha, Re, base, fx, fy, jr, cl, cd, g[8];",
            "/* 1. kinematics (eqs. 1-5) */"]
    body += emit(b.kinematics(), ["U_P", "omega", "theta", "rho", "mu", "chord", "x"], ["alpha", "Re"], "k")
    body += ["/* 2. polar cell */"]
    body += emit(b.cell(), ["alpha", "Re"], ["base", "fx", "fy", "jr"], "p")
    body += ["/* 3. corner reads (casadi's indexed read: NaN outside the table), bilinear Cl, Cd */"]
    for k, offs in enumerate(b.corner_offsets()):
        for c, off in enumerate(offs):
            body.append(f"g[{4 * k + c}] = AR_READ(polar, base + {_c_float(off)}, AR_POLAR_SIZE);")
    body += emit(b.bilinear(), [f"g[{i}]" for i in range(8)] + ["fx", "fy"], ["cl", "cd"], "b")
    body += ["/* 4. loads (eqs. 6-9) */"]
    body += emit(b.loads(), ["U_P", "omega", "rho", "nb", "chord", "x", "dx", "cl", "cd"],
                 ["dT[j]", "dQ[j]"], "l")
    if full:
        body += ["/* stall: alpha_crit(Re) linear in log10 Re between the table's critical angles */",
                 "{", "const double a0 = AR_READ_STALL(polar, jr), a1 = AR_READ_STALL(polar, jr + 1.);"]
        body += emit(b.stall(), ["alpha", "a0", "a1", "fy", "dx"], ["stalled_dx[j]"], "s")
        body += ["}"]
    return body


def _loop(name: str, outputs: str, body: list[str]) -> list[str]:
    return ([f"void {name}({_ARGS}, {outputs}) {{", "    int j;", "    AR_SIMD",
             "    for (j = 0; j < n; ++j) {"] + ["        " + line for line in body] + ["    }", "}", ""])


HEADER = """\
/* Generated by autorotation.native.sections from the Python core: do not edit.
 * The blade-element loop over the n sections of a rotor (eqs. 1-9), vectorisable: per section j
 * (mid-point x = r_root + (j + 1/2) dx) dT[j] N, dQ[j] N m and, for ar_sections_element, the stalled
 * span stalled_dx[j] m; polar: polar.bin (AR_POLAR_SIZE doubles). */
#ifndef AR_SECTIONS_H
#define AR_SECTIONS_H
void ar_sections_loads(%(args)s, double *restrict dT, double *restrict dQ);
void ar_sections_element(%(args)s, double *restrict dT, double *restrict dQ, double *restrict stalled_dx);
#endif
"""

PRELUDE = """\
/* Generated by autorotation.native.sections from the Python core: do not edit (see ar_sections.h). */
#include "ar_sections.h"
#include "ar_constants.h"
#include <math.h>

#ifdef AR_LIBMVEC /* glibc's vector math (x86-64): the loop's atan2 and log calls take its SIMD variants */
#pragma omp declare simd notinbranch
extern double atan2(double, double);
#pragma omp declare simd notinbranch
extern double log(double);
#endif
#ifdef AR_VECTORIZE /* compiled with -fopenmp-simd (library.py's fast flags) */
#define AR_SIMD _Pragma("omp simd")
#else
#define AR_SIMD
#endif
#define AR_FMIN(a, b) ((b) != (b) ? (a) : ((a) < (b) ? (a) : (b)))
#define AR_FMAX(a, b) ((b) != (b) ? (a) : ((a) > (b) ? (a) : (b)))
#define AR_SIGN(a) ((a) < 0. ? -1. : (a) > 0. ? 1. : (a))
/* casadi's indexed read of a data vector: element (int) idx, NaN if it lies outside */
#define AR_READ(table, idx, size) (((int)(idx)) >= 0 && ((int)(idx)) < (size) ? (table)[(int)(idx)] : NAN)
"""


def stall_prelude(b: SectionLoopBuilder) -> list[str]:
    """The C lines that read the polar's critical angles (the stall block's a0, a1)."""
    return [f"#define AR_N_STALL {int(b.polar.alpha_stall_deg.size)}",
            "/* the polar's critical (stall) angles, deg, per log10 Re column (Polar.alpha_stall_deg): in the",
            " * polar table after its (Cl, Cd) cells (expressions.polar_data), NaN outside, as casadi's read */",
            "#define AR_READ_STALL(polar, idx) (((int)(idx)) >= 0 && ((int)(idx)) < AR_N_STALL ? "
            "(polar)[AR_POLAR_STALL_OFFSET + (int)(idx)] : NAN)", ""]


def write(directory, polar: Polar | None = None):
    """Write ar_sections.c / ar_sections.h into ``directory``."""
    from pathlib import Path

    b = SectionLoopBuilder(polar)
    out = Path(directory)
    (out / "ar_sections.h").write_text(HEADER % {"args": _ARGS})
    text = [PRELUDE] + stall_prelude(b)
    text += _loop("ar_sections_loads", "double *restrict dT, double *restrict dQ", _body(b, False))
    text += _loop("ar_sections_element", "double *restrict dT, double *restrict dQ, double *restrict stalled_dx",
                  _body(b, True))
    (out / "ar_sections.c").write_text("\n".join(text))
