"""Prints pymoo's objective and constraint values at a few fixed points of every test problem,
as Rust constants for the tests in crates/moo/src/problems/ (run once; not part of CI).

    pip install pymoo==0.6.2
    python3 crates/moo/benches/compare/problems_pymoo_values.py
"""
import numpy as np
from pymoo.problems import get_problem

CASES = {
    "bnh": get_problem("bnh"),
    "osy": get_problem("osy"),
    "srn": get_problem("srn"),
    "tnk": get_problem("tnk"),
    "zdt1": get_problem("zdt1"),
    "zdt2": get_problem("zdt2"),
    "zdt3": get_problem("zdt3"),
    "zdt4": get_problem("zdt4"),
    "zdt6": get_problem("zdt6"),
    "dtlz1": get_problem("dtlz1"),
    "dtlz2": get_problem("dtlz2"),
}


def rust(a):
    return "[" + ", ".join(repr(float(v)) for v in a) + "]"


rng = np.random.default_rng(20240601)
for name, p in CASES.items():
    X = rng.uniform(p.xl, p.xu, (3, p.n_var))
    out = p.evaluate(X, return_values_of=["F", "G"])
    F, G = out
    print(f"// {name}: pymoo {p.__class__.__name__}, n_var = {p.n_var}")
    print(f"const PYMOO_{name.upper()}: [(&[f64], &[f64], &[f64]); 3] = [")
    for i in range(3):
        g = G[i] if G is not None and G.size else []
        print(f"    (&{rust(X[i])}, &{rust(F[i])}, &{rust(g)}),")
    print("];")
