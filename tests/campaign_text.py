"""Campaign files of the tests, built from shared pieces (one place for the design and
the two-input dispersion model most tests fly).

The pieces are plain TOML text; ``{...}`` fields stay in them for the modules that fill
their templates with ``str.format`` later (pass e.g. ``std="{std}"``).
"""

#: The test design: a point near the paper's Table 4 inflation-curve optimum.
DESIGN = """[design]
vehicle_mass_kg = 2641.4
altitude_m = 39096.0
flight_path_angle_deg = -25.43
mach = 3.0
"""


def two_inputs(std="2.0", cx_std=None, cx=True) -> str:
    """Altitude trigger; the deploy altitude N(0, ``std``) [m] and C_x [%] U(-5, 5), or
    N(0, ``cx_std``) when given, or left out (``cx=False``)."""
    text = f"""[trigger]
kind = "altitude"
[dispersions.altitude]
distribution = "normal"
mean = 0.0
std = {std}
"""
    if not cx:
        return text
    if cx_std is None:
        return text + '[dispersions.cx]\ndistribution = "uniform"\nlower = -5.0\nupper = 5.0\n'
    return text + f'[dispersions.cx]\ndistribution = "normal"\nmean = 0.0\nstd = {cx_std}\n'


def campaign(name: str, uncertainty: str, before: str = "", after: str = "",
             design: str = DESIGN) -> str:
    """``[campaign]`` named ``name``, the tables ``before``, ``design``, ``[uncertainty]``
    with the lines ``uncertainty``, then the tables ``after``."""
    return (f'\n[campaign]\nname = "{name}"\n{before}{design}[uncertainty]\n'
            f'{uncertainty.strip(chr(10))}\n{after}')
