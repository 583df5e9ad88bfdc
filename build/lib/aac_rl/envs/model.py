"""The MJCF model, built in code from a :class:`PegInHoleConfig`.

Two composer pieces:

* :class:`FixtureArena` — the static scene: a mocap body (so the per-episode hole offset is a
  ``mocap_pos`` write, no recompile) holding, per hole, a ring of identical convex *sector*
  meshes (wall + chamfer + top face each) and a bottom plate; plus floor, light and cameras.
  A single hole mesh would not work: MuJoCo collides the convex hull, i.e. a plug.
* :class:`PegEndEffector` — a flange on 3 slide + 3 hinge joints driven by integrated-velocity
  position servos (stiff, critically damped, gravity compensated), and below it, rigidly, the
  F/T sensor site and the pegs. The servo target is the *activation* of the ``intvelocity``
  actuators, so a control step's change of target is ramped linearly over the substeps by
  MuJoCo itself: a step change would show up as a force spike in the F/T signal.

World frame: z up, the nominal hole top (the centroid of the hole entrances) at the origin,
so with the joints at zero the peg tips sit exactly on the hole entrances.
"""

from __future__ import annotations

import math

import numpy as np
from dm_control import composer, mjcf

from aac_rl.envs.config import PegInHoleConfig

MM = 1e-3

# Contact parameters measured to give clean sub-millimetre contact (see docs/envs.md): a
# stiffer solref makes the peg bounce, MuJoCo's default is too soft for a 0.5 mm gap.
CONTACT_SOLREF = (0.01, 1.0)
CONTACT_SOLIMP = (0.99, 0.999, 0.001, 0.5, 2.0)
FLANGE_MASS_KG = 1.0
FLANGE_INERTIA = (5e-3, 5e-3, 5e-3)  # keeps the rotational servo well below the Nyquist rate
JOINT_NAMES = ("x", "y", "z", "rx", "ry", "rz")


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
        root.worldbody.add("geom", name="floor", type="plane", size=(0.5, 0.5, 0.01),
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


class PegEndEffector(composer.Entity):
    """6-DOF compliant end effector, F/T sensor and the rigidly mounted pegs."""

    def _build(self, config: PegInHoleConfig) -> None:  # type: ignore[override]
        self._mjcf_root = mjcf.RootElement(model="robot")
        length = config.peg_length_mm * MM
        flange = self._mjcf_root.worldbody.add("body", name="flange", pos=(0, 0, length),
                                               gravcomp=1)
        flange.add("inertial", pos=(0, 0, 0), mass=FLANGE_MASS_KG, diaginertia=FLANGE_INERTIA)
        flange.add("geom", name="flange", type="cylinder", size=(0.03, 0.004),
                   pos=(0, 0, 0.012), rgba=(0.25, 0.3, 0.4, 1), contype=0, conaffinity=0,
                   mass=0)
        axes = ((1, 0, 0), (0, 1, 0), (0, 0, 1))
        self.joints = [flange.add("joint", name=n, type="slide", axis=a)
                       for n, a in zip(JOINT_NAMES[:3], axes)]
        self.joints += [flange.add("joint", name=n, type="hinge", axis=a)
                        for n, a in zip(JOINT_NAMES[3:], axes)]

        # The sensor body: no joint, so the force/torque sensors read the full load the pegs
        # put on the flange (their gravity is compensated, so a free peg reads ~0).
        carrier = flange.add("body", name="ft", gravcomp=1)
        self.ft_site = carrier.add("site", name="ft", size=(0.004,), rgba=(1, 0.5, 0, 1))
        radius = config.peg_diameter_mm / 2 * MM
        self.pegs: list[mjcf.Element] = []
        self.tips: list[mjcf.Element] = []
        for i, (px, py) in enumerate(peg_offsets_mm(config) * MM):
            self.pegs.append(carrier.add(
                "geom", name=f"peg{i}", type="cylinder", size=(radius, length / 2),
                pos=(px, py, -length / 2), mass=config.peg_mass_kg, contype=1, conaffinity=0,
                condim=3, solref=CONTACT_SOLREF, solimp=CONTACT_SOLIMP,
                friction=(config.friction, 0.005, 1e-4), rgba=(0.85, 0.55, 0.2, 1)))
            self.tips.append(carrier.add("site", name=f"tip{i}", pos=(px, py, -length),
                                         size=(0.002,)))
        # The reference point of the observed position: the centroid of the peg tips.
        self.tip_centroid = carrier.add("site", name="tip", pos=(0, 0, -length),
                                        size=(0.002,))

        self.force_sensor = self._mjcf_root.sensor.add("force", name="force", site=self.ft_site)
        self.torque_sensor = self._mjcf_root.sensor.add("torque", name="torque",
                                                        site=self.ft_site)

        lim = self.target_limits(config)
        gains = [config.stiffness_n_per_m] * 3 + [config.rot_stiffness_nm_per_rad] * 3
        self.actuators = [
            self._mjcf_root.actuator.add("intvelocity", name=j.name, joint=j, kp=kp,
                                         dampratio=1.0, actrange=(lo, hi))
            for j, kp, lo, hi in zip(self.joints, gains, lim[0], lim[1])
        ]

    @staticmethod
    def target_limits(config: PegInHoleConfig) -> tuple[np.ndarray, np.ndarray]:
        """Lower and upper bounds of the servo targets in joint space (m, rad)."""
        xy = config.workspace_xy_mm * MM
        rot = math.radians(config.workspace_rot_deg)
        low = np.array([-xy, -xy, -(config.hole_depth_mm + 5.0) * MM, -rot, -rot, -rot])
        high = np.array([xy, xy, config.workspace_up_mm * MM, rot, rot, rot])
        return low, high

    @property
    def mjcf_model(self) -> mjcf.RootElement:
        return self._mjcf_root
