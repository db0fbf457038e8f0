"""The specs of the presets derived from geometry: pure data, built on demand.

Each is an :class:`ArmSpec`, so ``--set links.2.friction=0.1`` works on a preset exactly as on a
spec file.  :mod:`presets` lists them by name.
"""

from __future__ import annotations

ROD_M, ROD_L = 0.3, 0.3  # identical uniform rods (Table 2's masses and lengths), the benchmark's chain


def _rod(actuated: bool = True, friction: float = 0.0, m: float = ROD_M, l: float = ROD_L) -> dict:
    return {"joint": "R", "mass": m, "length": l, "com": l / 2, "inertia": m * l * l / 12, "friction": friction, "actuated": actuated}


def planar_chain_spec(n: int = 3):
    from armrank.core.arms.spec import spec_from_dict

    return spec_from_dict({
        "name": "planar-chain", "kind": "planar", "plane": "vertical", "angles": "relative", "zero": "down",
        "description": f"{n} identical uniform rods (0.3 kg, 0.3 m), vertical plane, relative angles from hanging down",
        "links": [_rod() for _ in range(n)],
    })


def scara_dh_spec():
    """SCARA R-R-P from standard DH parameters (Spong's SCARA table) with the numbers of Table 2.

    Link 1: a = l1, alpha = 0; link 2: a = l2, alpha = pi (z2 points down); link 3: prismatic
    along z2.  Centres of mass at half the link (lc = l/2, i.e. x = -l/2 in the distal frame);
    J1, J2, J3 are the moments about the vertical axis (Izz).  Gravity along -z0.
    """
    from armrank.core.arms.spec import spec_from_dict

    l1 = l2 = 0.3
    return spec_from_dict({
        "name": "scara-dh", "kind": "dh", "gravity": 9.81,
        "description": "SCARA R-R-P derived from DH geometry with the numbers of Table 2 (compare with the verbatim 'scara')",
        "links": [
            {"joint": "R", "mass": 0.3, "a": l1, "alpha": 0.0, "d": 0.0, "theta": 0.0, "com": [-l1 / 2, 0, 0],
             "inertia": [0.0, 0.0, 0.0208], "label": "theta1 [rad]"},
            {"joint": "R", "mass": 0.3, "a": l2, "alpha": "pi", "d": 0.0, "theta": 0.0, "com": [-l2 / 2, 0, 0],
             "inertia": [0.0, 0.0, 0.0127], "label": "theta2 [rad]"},
            {"joint": "P", "mass": 0.3, "a": 0.0, "alpha": 0.0, "d": 0.0, "theta": 0.0, "com": [0, 0, 0],
             "inertia": [0.0, 0.0, 0.0127], "label": "d3 [m], down"},
        ],
    })


def lee_3link_spec():
    """Lee (2005): three links in a vertical plane, absolute angles from the horizontal (eqs. 3-5),
    CG at mid-link, viscous joint friction on relative rates (eq. 31), inputs the link torques of
    eq. (29) (``torques = "link"``: u_i acts on link i's absolute angle).  Lee prints no numbers;
    armrank uses uniform rods of 1 kg and 0.5 m and k_i = 0.1 N m s/rad."""
    from armrank.core.arms.spec import spec_from_dict

    return spec_from_dict({
        "name": "lee-3link", "kind": "planar", "plane": "vertical", "angles": "absolute", "zero": "horizontal",
        "friction_model": "relative", "torques": "link",
        "description": "Lee's three-link arm: absolute angles from horizontal, friction eq. (31); no numbers in Lee: 1 kg, 0.5 m rods, k = 0.1",
        "links": [_rod(friction=0.1, m=1.0, l=0.5) for _ in range(3)],
    })


def pendubot_spec():
    from armrank.core.arms.spec import spec_from_dict

    return spec_from_dict({
        "name": "pendubot", "kind": "planar", "plane": "vertical", "angles": "relative", "zero": "down",
        "description": "two rods (0.3 kg, 0.3 m), vertical plane, hanging down; only joint 1 (shoulder) driven",
        "links": [_rod(True), _rod(False)],
    })


def acrobot_spec():
    from armrank.core.arms.spec import spec_from_dict

    return spec_from_dict({
        "name": "acrobot", "kind": "planar", "plane": "vertical", "angles": "relative", "zero": "down",
        "description": "two rods (0.3 kg, 0.3 m), vertical plane, hanging down; only joint 2 (elbow) driven",
        "links": [_rod(False), _rod(True)],
    })
