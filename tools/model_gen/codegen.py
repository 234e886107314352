"""Shared C++ emission for the model generators.

Every generated function is straight-line code: the inputs are unpacked into
named locals, sympy.cse factors out common subexpressions over *all* outputs of
the function at once, and each output is a plain assignment.  The printer
expands small integer powers into products (std::pow(x, 2) is not reliably
folded) and prints rationals as double literals.

Determinism: the output depends only on the expressions and on the order in
which the outputs are listed; string hashing can change the iteration order of
some SymPy internals, so the generators re-execute themselves with
PYTHONHASHSEED=0, and seed SymPy's random generator so that the run time is
the same each time too (see ensure_deterministic_hashing).
"""

import os
import sys

import sympy as sp
from sympy.printing.cxx import CXX11CodePrinter


def ensure_deterministic_hashing():
    """Re-exec the interpreter with PYTHONHASHSEED=0 unless it is already set
    so, and seed SymPy's random generator: its multivariate factorization
    (inside trigsimp) starts from random evaluation points, which change how
    long it takes (not what it finds) from run to run."""
    if os.environ.get("PYTHONHASHSEED") != "0":
        env = dict(os.environ, PYTHONHASHSEED="0")
        os.execve(sys.executable, [sys.executable] + sys.argv, env)
    import sympy.core.random
    sympy.core.random.seed(0)


class FastCxxPrinter(CXX11CodePrinter):
    """C++ printer that avoids std::pow for integer exponents."""

    def _print_Pow(self, expr):
        base, exp = expr.as_base_exp()
        if exp.is_Integer and exp != 0 and abs(int(exp)) <= 4:
            b = self.parenthesize(base, sp.printing.precedence.PRECEDENCE["Mul"])
            prod = "*".join([b] * abs(int(exp)))
            # Always parenthesized: the Mul printer places positive powers after '/' unwrapped.
            return "(%s)" % prod if exp > 0 else "(1.0/(%s))" % prod
        if exp == sp.Rational(1, 2):
            return "std::sqrt(%s)" % self._print(base)
        if exp == -sp.Rational(1, 2):
            return "1.0/std::sqrt(%s)" % self._print(base)
        return super()._print_Pow(expr)

    def _print_Rational(self, expr):
        return "%d.0/%d.0" % (expr.p, expr.q)

    def _print_Integer(self, expr):
        return "%d.0" % int(expr)


_printer = FastCxxPrinter()


def cxx(expr):
    return _printer.doprint(expr)


def emit_body(outputs, indent="    ", local="const double"):
    """outputs: list of (lhs C++ string, sympy expression). Returns code lines."""
    exprs = [e for _, e in outputs]
    replacements, reduced = sp.cse(exprs, symbols=sp.numbered_symbols("t"), order="canonical",
                                   optimizations="basic")
    lines = []
    for sym, sub in replacements:
        lines.append("%s%s %s = %s;" % (indent, local, sym, cxx(sub)))
    for (lhs, _), e in zip(outputs, reduced):
        lines.append("%s%s = %s;" % (indent, lhs, cxx(e)))
    return lines


def monomial_form(expr, variables, inner_keys):
    """expr as a sum over monomials in `variables` (e.g. velocities and torques),
    each coefficient collected over `inner_keys` (e.g. sin/cos symbols).

    The equations of motion are polynomials of low degree in the rates and
    torques with trigonometric coefficients; written this way CSE shares the
    coefficients between f and its derivatives (about half the operations of
    the fully expanded form for the ballbot).
    """
    poly = sp.Poly(sp.expand(expr), *variables)
    terms = []
    for monomial, coefficient in poly.terms():
        power = sp.Mul(*[v**k for v, k in zip(variables, monomial)])
        terms.append(sp.collect(sp.expand(coefficient), inner_keys) * power)
    return sp.Add(*terms)


class DerivedConstants:
    """Parameter-only subexpressions, hoisted out of the per-call code.

    Every maximal subexpression (and every group of factors or terms of a
    product or sum) that depends on the physical constants only becomes one
    entry c.k[i], computed once when the model is constructed. The per-call
    code then never recomputes e.g. m_a*l*r_k or 1/r_w.
    """

    def __init__(self, constant_symbols, array="k", filler="compute_derived_constants"):
        self.constants = set(constant_symbols)
        self.array = array    # the Constants member that holds the entries
        self.filler = filler  # the generated function that fills it
        self.entries = []  # (symbol, expression in the raw constants)
        self.lookup = {}

    def _is_constant(self, e):
        return e.free_symbols <= self.constants

    def _name(self, e):
        if e.is_Number or e in self.constants:
            return e
        if e not in self.lookup:
            sym = sp.Symbol("c.%s[%d]" % (self.array, len(self.entries)))
            self.entries.append((sym, e))
            self.lookup[e] = sym
        return self.lookup[e]

    def hoist(self, e):
        if e.is_Atom:
            return e
        if self._is_constant(e):
            return self._name(e)
        if e.is_Mul or e.is_Add:
            constant = [a for a in e.args if self._is_constant(a)]
            rest = [self.hoist(a) for a in e.args if not self._is_constant(a)]
            if constant:
                rest.append(self._name(e.func(*constant)))
            return e.func(*rest)
        return e.func(*[self.hoist(a) for a in e.args])

    def count(self):
        return len(self.entries)

    def emit_assignments(self):
        return emit_body([("%s" % sym, e) for sym, e in self.entries])


def function_code(signature, outputs, prelude, derived, returns=None, generic=False):
    """A straight-line C++ function. prelude: [(local name, C++ initializer)],
    declared only when an output uses the name; derived: DerivedConstants or None.
    generic: the signature is a template over its argument types (doubles or
    lanes of them); locals are `const auto` and sin/cos are called unqualified,
    with std::sin/std::cos in scope for doubles."""
    if derived is not None:
        outputs = [(lhs, derived.hoist(e)) for lhs, e in outputs]
    used = set()
    for _, e in outputs:
        used |= {sym.name for sym in e.free_symbols}
    lines = [signature + " {"]
    local = "const auto" if generic else "const double"
    declared = [(n, v) for n, v in prelude if n in used]
    if generic:
        declared = [(n, v.replace("std::sin(", "sin(").replace("std::cos(", "cos(")) for n, v in declared]
        lines += ["    using std::%s;" % f for f in ("cos", "sin") if any("%s(" % f in v for _, v in declared)]
    lines += ["    %s %s = %s;" % (local, n, v) for n, v in declared]
    lines += emit_body(outputs, local=local)
    if returns:
        lines.append("    return %s;" % returns)
    lines.append("}")
    return "\n".join(lines)


def constants_header(generator, namespace, raw_names, derived, description, more_derived=()):
    """derived: the DerivedConstants of the model's functions; more_derived:
    those of further function sets over the same raw constants, each in its
    own array (filled by its own function)."""
    fields = "\n".join("    double %s;" % n for n in raw_names)
    arrays = "\n".join("    double %s[%d];" % (d.array, max(d.count(), 1)) for d in (derived,) + tuple(more_derived))
    more = "".join("\n// %d more in %s[] for the functions that read them, filled by %s()."
                   % (max(d.count(), 1), d.array, d.filler) for d in more_derived)
    return """// GENERATED by tools/model_gen/%(gen)s -- do not edit by hand.
// %(description)s
// The raw physical constants (SI units) and %(n)d derived parameter-only
// subexpressions k[], filled once by compute_derived_constants().%(more)s
#pragma once

namespace %(ns)s {

struct Constants {
%(fields)s
%(arrays)s
};

}  // namespace %(ns)s
""" % dict(gen=generator, description=description, n=max(derived.count(), 1), ns=namespace, fields=fields,
           arrays=arrays, more=more)


def derived_function(derived):
    lines = ["// Fills c.%s[] from the raw constants; call once after setting them." % derived.array,
             "inline void %s(Constants& c) {" % derived.filler]
    lines += derived.emit_assignments()
    lines.append("}")
    return "\n".join(lines)


REPOSITORY_ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))


def repository_path(relative):
    return os.path.join(REPOSITORY_ROOT, relative)


def write_file(text, path):
    with open(path, "w", encoding="utf-8", newline="\n") as f:
        f.write(text)


def run_generator(name, description, generate, dynamics_path, constants_path):
    """The command line every generator shares: write the dynamics and the
    constants header (by default into the repository), report the time."""
    import argparse
    import time
    parser = argparse.ArgumentParser(description=description)
    parser.add_argument("--output", default=repository_path(dynamics_path),
                        help="dynamics header (default: %(default)s)")
    parser.add_argument("--constants-output", default=repository_path(constants_path),
                        help="constants header (default: %(default)s)")
    args = parser.parse_args()
    start = time.time()
    dynamics, constants = generate()
    write_file(dynamics, args.output)
    write_file(constants, args.constants_output)
    print("%s: %.1f s" % (name, time.time() - start), file=sys.stderr)
