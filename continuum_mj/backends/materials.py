"""Backbone materials of real continuum robots, as named `MujocoConfig` parameter sets.

Each entry gives the bending stiffness EI (N m^2), the backbone's line density
(kg/m), its radius (m, for the rotational inertia of the cross-section), the
material damping as a time constant (s; bending damping = damping_time * EI,
a Kelvin-Voigt beam) and the spacer disks (count per 0.1 m section, mass
each), taken from the published robot named in ``source`` and applied to this
project's 3 x 0.1 m geometry.  ``assets/README.md`` records the arithmetic.

Use one through a preset (the ``realistic`` rung uses ``niti_tdcr``), or
``mujoco_options={"material": "spring_steel"}`` / ``--physics material=...``:
the material's fields are filled in first, and any field given next to it wins.
"""

from __future__ import annotations

import math
from typing import Any

MATERIALS: dict[str, dict[str, Any]] = {
    # The round-1 default: a 10 mm printed / elastomer trunk (EI and density chosen, not measured).
    "elastomer": dict(bending_stiffness=0.02, line_density=1250.0 * math.pi * 0.005**2, radius=0.005,
                      damping_time=0.1, disks_per_section=0, disk_mass=0.0),
    # Rao et al., Front. Robot. AI 2021 (tdcr-modeling, tdcr_2segments.m): NiTi rod, E = 54 GPa,
    # d = 1.4 mm -> EI = E pi d^4 / 64 = 1.02e-2 N m^2; rod 0.0115 kg/m; 0.2 g spacer disks every
    # 20 mm (10 per 200 mm section -> 5 per 0.1 m section).  Damping: the 0.1 s time constant
    # fitted to a NiTi tendon robot by OpenCR-MuJoCo (damping = 0.1 x stiffness).
    "niti_tdcr": dict(bending_stiffness=54e9 * math.pi * 1.4e-3**4 / 64, line_density=0.0115, radius=0.7e-3,
                      damping_time=0.1, disks_per_section=5, disk_mass=0.2e-3),
    # OpenCR-MuJoCo hardware robot (ftdcr_v4 system identification): E = 50 GPa, r = 0.5 mm
    # -> EI = 2.45e-3 N m^2; effective density 37,708 kg/m^3 with the disks lumped -> 0.0296 kg/m;
    # damping = 0.1 x stiffness.
    "opencr_niti": dict(bending_stiffness=50e9 * math.pi * 0.5e-3**4 / 4, line_density=37708.0 * math.pi * 0.5e-3**2,
                        radius=0.5e-3, damping_time=0.1, disks_per_section=0, disk_mass=0.0),
    # Till / Rucker spring-steel tendon robot (ContinuumRobotExamples): E = 207 GPa, d = 1.35 mm
    # -> EI = 3.37e-2 N m^2; 0.034 kg over 0.714 m -> 0.0476 kg/m; bending damping
    # 5e-4 N m^2 s stated -> damping_time = 5e-4 / EI = 0.015 s.
    "spring_steel": dict(bending_stiffness=207e9 * math.pi * 1.35e-3**4 / 64, line_density=0.034 / 0.714,
                         radius=0.675e-3, damping_time=5e-4 / (207e9 * math.pi * 1.35e-3**4 / 64),
                         disks_per_section=0, disk_mass=0.0),
    # BR2 soft pneumatic arm (BR2-simulator, rod_library/standard.json): E = 1.56 MPa fitted, tube
    # r_out 8.52 mm, r_in 4.76 mm -> EI = E pi (r_out^4 - r_in^4) / 4 = 5.8e-3 N m^2; effective
    # density 4300 kg/m^3 -> 0.67 kg/m.  Damping not published: 0.1 s chosen.  Gravity dominates
    # (rho g L^3 / EI = 31 on 0.3 m): without shape feedback it cannot hold itself up.
    "silicone_br2": dict(bending_stiffness=1.56e6 * math.pi * (8.52e-3**4 - 4.76e-3**4) / 4,
                         line_density=4300.0 * math.pi * (8.52e-3**2 - 4.76e-3**2), radius=8.52e-3,
                         damping_time=0.1, disks_per_section=0, disk_mass=0.0),
}

MATERIAL_DOCS = {
    "elastomer": "10 mm printed/elastomer trunk, EI 0.02 N m^2, 98 g/m (round-1 default, chosen)",
    "niti_tdcr": "NiTi rod 1.4 mm + 0.2 g disks every 20 mm, EI 0.0102 N m^2, 21.5 g/m (Rao et al. 2021)",
    "opencr_niti": "NiTi rod 1 mm, disks lumped, EI 0.00245 N m^2, 29.6 g/m (OpenCR-MuJoCo sysid)",
    "spring_steel": "spring-steel rod 1.35 mm, EI 0.0337 N m^2, 47.6 g/m, damping 5e-4 N m^2 s (Till/Rucker)",
    "silicone_br2": "BR2 silicone soft arm, EI 0.0058 N m^2, 670 g/m (BR2-simulator)",
}


def round_rod(radius: float, youngs_modulus: float, density: float) -> dict[str, float]:
    """A solid round rod's ``bending_stiffness`` EI = E pi r^4 / 4 (N m^2) and ``line_density``
    rho pi r^2 (kg/m), with its ``radius``: the `MujocoConfig` fields of a backbone of that rod."""
    return {"bending_stiffness": youngs_modulus * math.pi * radius ** 4 / 4,
            "line_density": density * math.pi * radius ** 2, "radius": radius}


def expand_material(fields: dict[str, Any]) -> dict[str, Any]:
    """``fields`` with a ``material`` key replaced by that material's parameters (explicit fields win)."""
    if "material" not in fields:
        return dict(fields)
    rest = dict(fields)
    name = rest.pop("material")
    if name not in MATERIALS:
        raise ValueError(f"unknown material {name!r}; choose one of {sorted(MATERIALS)}")
    return {**MATERIALS[name], **rest}
