"""The MJCF model, built in code from a :class:`PegInHoleConfig`.

Two composer pieces:

* :class:`FixtureArena` — the static scene: a mocap body (so the per-episode hole offset is a
  ``mocap_pos`` write, no recompile) holding, per hole, a ring of identical convex *sector*
  meshes (wall + chamfer + top face each) and a bottom plate; plus floor, light and cameras.
  A single hole mesh would not work: MuJoCo collides the convex hull, i.e. a plug.
* :func:`add_peg_holder` — the F/T sensor site and the pegs, rigidly below a robot's flange
  (the robots themselves are in :mod:`aac_rl.envs.robots`).

World frame: z up, the nominal hole top (the centroid of the hole entrances) at the origin,
so with the joints at zero the peg tips sit exactly on the hole entrances.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np
from dm_control import composer, mjcf

from aac_rl.envs.config import PegInHoleConfig

MM = 1e-3

# Contact parameters measured to give clean sub-millimetre contact (see docs/envs.md): a
# stiffer solref makes the peg bounce, MuJoCo's default is too soft for a 0.5 mm gap.
CONTACT_SOLREF = (0.01, 1.0)
CONTACT_SOLIMP = (0.99, 0.999, 0.001, 0.5, 2.0)


def peg_offsets_mm(config: PegInHoleConfig) -> np.ndarray:
    """(n_pegs, 2) xy offsets of the pegs (and holes) from their centroid."""
    s = config.peg_spacing_mm
    if config.n_pegs == 1:
        return np.zeros((1, 2))
    if config.n_pegs == 2:
        return np.array([[-s / 2, 0.0], [s / 2, 0.0]])
    angles = np.radians([90.0, 210.0, 330.0])
    return s / math.sqrt(3.0) * np.stack([np.cos(angles), np.sin(angles)], axis=1)


def sector_vertices(config: PegInHoleConfig) -> np.ndarray:
    """Vertices (m) of one convex sector of the bore, centred on the +x axis.

    Its radial profile is the convex polygon bottom-inner, bottom-outer, top-outer,
    chamfer-top, chamfer-bottom; extruded over the sector's angle with chord faces whose
    inner one touches the bore radius (the corners sit at ``radius / cos(half angle)``).
    """
    r = config.hole_diameter_mm / 2
    w = config.chamfer_mm
    h_c = w * math.tan(math.radians(config.chamfer_angle_deg))
    outer = r + w + config.wall_mm
    depth = config.hole_depth_mm
    profile = [(r, -depth), (outer, -depth), (outer, 0.0), (r + w, 0.0), (r, -h_c)]
    half = math.pi / config.n_sectors
    vertices = [
        (rho / math.cos(half) * math.cos(a), rho / math.cos(half) * math.sin(a), z)
        for a in (-half, half)
        for rho, z in profile
    ]
    return np.asarray(vertices) * MM


class FixtureArena(composer.Arena):
    """Floor, lights, cameras and the chamfered multi-hole fixture (a mocap body)."""

    def _build(self, config: PegInHoleConfig) -> None:  # type: ignore[override]
        super()._build(name="peg_in_hole")
        root = self._mjcf_root
        root.option.timestep = config.timestep_s
        root.option.integrator = "implicitfast"
        root.option.solver = "Newton"
        root.option.cone = "elliptic"
        root.option.impratio = 10
        root.option.iterations = 100
        root.option.tolerance = 1e-8
        # composer.Arena ships a skybox and a ground-less worldbody; add what a viewer needs.
        root.worldbody.add("light", pos=(0.0, -0.3, 0.6), dir=(0.0, 0.5, -1.0),
                           diffuse=(0.8, 0.8, 0.8))
        floor_z = -(config.hole_depth_mm + 10.0) * MM
        self.floor = root.worldbody.add("geom", name="floor", type="plane", size=(0.5, 0.5, 0.01),
                                        pos=(0, 0, floor_z), rgba=(0.35, 0.38, 0.42, 1),
                                        contype=0, conaffinity=0)
        root.worldbody.add("camera", name="front", pos=(0.0, -0.32, 0.12),
                           xyaxes=(1, 0, 0, 0, 0.35, 1), fovy=40)
        root.worldbody.add("camera", name="close", pos=(0.0, -0.12, 0.02),
                           xyaxes=(1, 0, 0, 0, 0.15, 1), fovy=40)

        root.asset.add("mesh", name="sector", vertex=sector_vertices(config).ravel())
        self.fixture = root.worldbody.add("body", name="fixture", mocap=True)
        contact = dict(contype=0, conaffinity=1, condim=3, solref=CONTACT_SOLREF,
                       solimp=CONTACT_SOLIMP, friction=(config.friction, 0.005, 1e-4),
                       rgba=(0.62, 0.64, 0.68, 1))
        bottom_half = 5.0 * MM
        outer = (config.hole_diameter_mm / 2 + config.chamfer_mm + config.wall_mm) * MM
        self.contact_geoms: list[mjcf.Element] = []
        for i, (hx, hy) in enumerate(peg_offsets_mm(config) * MM):
            for k in range(config.n_sectors):
                self.contact_geoms.append(self.fixture.add(
                    "geom", name=f"hole{i}_sector{k}", type="mesh", mesh="sector",
                    pos=(hx, hy, 0.0), euler=(0, 0, 360.0 * k / config.n_sectors), **contact))
            self.contact_geoms.append(self.fixture.add(
                "geom", name=f"hole{i}_bottom", type="box", size=(outer, outer, bottom_half),
                pos=(hx, hy, -config.hole_depth_mm * MM - bottom_half), **contact))


    def stand_on_floor(self, floor_z: float) -> None:
        """Lower the (visual) floor to ``floor_z`` and put the fixture on a pedestal."""
        top = float(self.floor.pos[2])
        self.floor.pos = (0.0, 0.0, floor_z)
        self.floor.size = (3.0, 3.0, 0.01)
        self._mjcf_root.worldbody.add(
            "geom", name="pedestal", type="box", size=(0.2, 0.2, (top - floor_z) / 2),
            pos=(0.0, 0.0, (top + floor_z) / 2), rgba=(0.45, 0.47, 0.5, 1),
            contype=0, conaffinity=0)


class PegHolder(NamedTuple):
    """The F/T sensor and the pegs below it, rigidly mounted on a robot's flange."""

    body: mjcf.Element
    """The sensor body: no joint, so the force/torque sensors read the full load the pegs put
    on the flange (including their weight: a hanging peg reads Fz = -m g)."""
    ft_site: mjcf.Element
    force_sensor: mjcf.Element
    torque_sensor: mjcf.Element
    pegs: list[mjcf.Element]
    tips: list[mjcf.Element]
    tip_centroid: mjcf.Element
    """The reference point of the observed position: the centroid of the peg tips."""


def add_peg_holder(root: mjcf.RootElement, flange: mjcf.Element, config: PegInHoleConfig,
                   **body_attributes) -> PegHolder:
    """Attach the F/T sensor body with ``config.n_pegs`` pegs to ``flange``.

    The holder's frame is the sensor frame: origin at the F/T site, pegs along -z, so it is
    aligned with the world (and the fixture) when the pegs point straight down.
    """
    length = config.peg_length_mm * MM
    carrier = flange.add("body", name="ft", **body_attributes)
    ft_site = carrier.add("site", name="ft", size=(0.004,), rgba=(1, 0.5, 0, 1))
    radius = config.peg_diameter_mm / 2 * MM
    pegs: list[mjcf.Element] = []
    tips: list[mjcf.Element] = []
    for i, (px, py) in enumerate(peg_offsets_mm(config) * MM):
        pegs.append(carrier.add(
            "geom", name=f"peg{i}", type="cylinder", size=(radius, length / 2),
            pos=(px, py, -length / 2), mass=config.peg_mass_kg, contype=1, conaffinity=0,
            condim=3, solref=CONTACT_SOLREF, solimp=CONTACT_SOLIMP,
            friction=(config.friction, 0.005, 1e-4), rgba=(0.85, 0.55, 0.2, 1)))
        tips.append(carrier.add("site", name=f"tip{i}", pos=(px, py, -length),
                                size=(0.002,)))
    tip_centroid = carrier.add("site", name="tip", pos=(0, 0, -length), size=(0.002,))
    force_sensor = root.sensor.add("force", name="force", site=ft_site)
    torque_sensor = root.sensor.add("torque", name="torque", site=ft_site)
    return PegHolder(carrier, ft_site, force_sensor, torque_sensor, pegs, tips, tip_centroid)
