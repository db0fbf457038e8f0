"""Which targets name a robot description file (URDF, MuJoCo MJCF), told by the name alone.

Kept apart from the readers (core/arms/urdf.py, core/arms/mjcf.py) so that telling a preset name from a robot
file loads neither of them nor ``xml.etree``: ``armrank analyze scara`` asks this twice.
"""

from __future__ import annotations

URDF_SUFFIX = ".urdf"
MJCF_SUFFIXES = (".xml", ".mjcf")
"""The suffixes of an MJCF target (a ``.xml`` whose root is ``<robot>`` is pointed at the URDF reader)."""


def is_mjcf(target: str) -> bool:
    """Whether TARGET names an MJCF file (read by MuJoCo)."""
    return target.lower().endswith(MJCF_SUFFIXES)


def is_robot_file(target: str) -> bool:
    """Whether TARGET names a robot description (URDF or MJCF), built by the numeric engine only, with links to choose."""
    return target.lower().endswith(URDF_SUFFIX) or is_mjcf(target)
