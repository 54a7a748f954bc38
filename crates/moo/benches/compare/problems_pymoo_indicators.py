"""Prints pymoo's GD, IGD, GD+, IGD+ and hypervolume for the fixed sets used in the tests of
crates/moo/src/indicators/ (run once; not part of CI).

    pip install pymoo==0.6.2
    python3 crates/moo/benches/compare/problems_pymoo_indicators.py
"""
import numpy as np
from pymoo.indicators.gd import GD
from pymoo.indicators.igd import IGD
from pymoo.indicators.gd_plus import GDPlus
from pymoo.indicators.igd_plus import IGDPlus
from pymoo.indicators.hv import HV

ref = np.array([[0.0, 1.0], [0.25, 0.5], [0.5, 0.25], [1.0, 0.0]])
F = np.array([[0.1, 1.2], [0.3, 0.4], [0.9, 0.3], [0.6, 0.6]])
for name, cls in [("GD", GD), ("IGD", IGD), ("GD_PLUS", GDPlus), ("IGD_PLUS", IGDPlus)]:
    print(f"const PYMOO_{name}: f64 = {float(cls(ref)(F))!r};")

# Hypervolume of a fixed 3-objective and 4-objective set.
F3 = np.array([[0.1, 0.8, 0.5], [0.4, 0.4, 0.4], [0.9, 0.1, 0.2], [0.5, 0.6, 0.1], [0.2, 0.2, 0.9]])
print(f"const PYMOO_HV3: f64 = {float(HV(ref_point=np.array([1.0, 1.0, 1.0]))(F3))!r};")
F4 = np.array([[0.1, 0.8, 0.5, 0.3], [0.4, 0.4, 0.4, 0.4], [0.9, 0.1, 0.2, 0.6],
               [0.5, 0.6, 0.1, 0.2], [0.2, 0.2, 0.9, 0.7], [0.3, 0.5, 0.6, 0.1]])
print(f"const PYMOO_HV4: f64 = {float(HV(ref_point=np.array([1.0, 1.0, 1.0, 1.0]))(F4))!r};")
