"""Host-side code generators (sympy derivations turned into plain Python for the flight software).

sympy is a development dependency: only :mod:`tools` imports it; the generated modules use :mod:`math` only.
"""
