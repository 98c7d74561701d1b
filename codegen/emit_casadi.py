"""CasADi back end: a Python module that rebuilds each program as a casadi.Function.

The module imports casadi only when ``functions()`` is called, so the
runtime package never needs casadi unless the user asks for it. Input and
output names follow the C header (CasADi's ``in_names`` / ``out_names``).
"""
from __future__ import annotations

from sympy.printing.str import StrPrinter


class _Printer(StrPrinter):
    def __init__(self, slots):
        super().__init__({"full_prec": True})
        self._slots = slots

    def _print_Symbol(self, expr):
        return self._slots.get(expr, expr.name)

    def _print_Rational(self, expr):
        return f"({expr.p}.0/{expr.q}.0)"

    def _print_Pi(self, expr):
        return "pi"


def _function_source(program):
    slots = {}
    for arg in program.arguments:
        for k, sym in enumerate(arg.symbols):
            slots[sym] = f"{arg.name}[{k}]"
    printer = _Printer(slots)
    lines = [f"def _{program.name}(ca):",
             f'    """{program.doc}"""',
             "    sin, cos, tan, sqrt, atan, atan2, exp, log = (ca.sin, ca.cos, ca.tan, ca.sqrt,",
             "        ca.atan, ca.atan2, ca.exp, ca.log)",
             "    Max, Min, sign, Abs = ca.fmax, ca.fmin, ca.sign, ca.fabs",
             "    pi = ca.pi"]
    for arg in program.arguments:
        lines.append(f'    {arg.name} = ca.SX.sym("{arg.name}", {len(arg.symbols)})')
    for sym, expr in program.temporaries:
        lines.append(f"    {sym.name} = {printer.doprint(expr)}")
    lines.append(f"    out = ca.SX.zeros({program.size})")
    for k, expr in enumerate(program.outputs):
        if expr != 0:
            lines.append(f"    out[{k}] = {printer.doprint(expr)}")
    names = ", ".join(f'"{arg.name}"' for arg in program.arguments)
    symbols = ", ".join(arg.name for arg in program.arguments)
    lines.append(f'    return ca.Function("{program.name}", [{symbols}], [out], [{names}], ["out"])')
    return "\n".join(lines) + "\n"


def module_source(model, banner, programs):
    banner_py = "\n".join("# " + line.strip(" /*").rstrip() if line.strip() else "#"
                          for line in banner.splitlines())
    out = [banner_py,
           f'"""CasADi functions of the {model} model (generated; do not edit)."""', ""]
    for program in programs:
        out.append(_function_source(program))
        out.append("")
    names = ", ".join(f'"{p.name}": _{p.name}' for p in programs)
    out.append(f"_BUILDERS = {{{names}}}")
    out.append("")
    out.append("")
    out.append("def functions(names=None):")
    out.append('    """Build the casadi.Function objects (all, or those named)."""')
    out.append("    import casadi as ca")
    out.append("    wanted = list(_BUILDERS) if names is None else list(names)")
    out.append("    return {name: _BUILDERS[name](ca) for name in wanted}")
    out.append("")
    return "\n".join(out)
