"""Task-space impedance control of a site (paper eq. 9), run before every physics step.

With the desired inertia M_d equal to the arm's own task-space inertia Lambda, impedance control
needs no force measurement:

    tau = J^T [K_d (x_e - x) + B_d (xdot_e - xdot)] + qfrc_bias + N [K_n (q_rest - q) - D_n qdot]

on the arm's six joints (further dofs, e.g. a passive compliant wrist beyond the site, are left
to their own passive forces). Where the model compensates gravity itself (``gravcomp``), the law
adds only the rest of the bias, ``qfrc_bias - qfrc_gravcomp``.

J is the site's Jacobian (``mj_jacSite``), ``qfrc_bias`` MuJoCo's gravity + Coriolis forces,
``N = I - J^T Lambda J M^-1`` the dynamically consistent null-space projector (``mj_solveM``;
Lambda = (J M^-1 J^T)^-1), which for a 6-DOF arm and a 6-D task only acts near singularities.
The closed loop is ``Lambda xddot + B_d (xdot - xdot_e) + K_d (x - x_e) = F_ext``: a static
external force F displaces the site by ``K_d^-1 F``. K_d and B_d are diagonal (translation in
N/m and N s/m along the world axes, rotation in Nm/rad and Nm s/rad); by default B_d is critical
damping for Lambda's diagonal at the rest posture.

The equilibrium x_e moves linearly over the substeps of a control step (a step change would
show up in the F/T signal) at the velocity xdot_e. Damping the absolute velocity instead makes
the arm lag ``B_d xdot / K_d`` behind (27 mm at 75 mm/s; the scripted insertion then took 50-60
steps instead of 29-31). The rotational part of xdot_e is the rate of the x-y-z angles, the
angular velocity to first order (the angles stay within ``workspace_rot_deg``).
"""

from __future__ import annotations

import math

import mujoco
import numpy as np

from aac_rl.envs.config import PegInHoleConfig


class TaskSpaceImpedance:
    """Writes the joint torques ``ctrl[:6]`` of a 6-DOF arm whose motors are the first six
    actuators.

    Args:
        model, data: the compiled model and its data (the arm's joints are its first six
            dofs).
        site_id: the controlled site (the F/T site).
        config: ``arm_stiffness`` (K_d), ``arm_damping`` (B_d), ``arm_stiffness_scale_max``,
            ``arm_nullspace_kp`` (K_n; D_n = 2 sqrt(K_n) for unit joint inertia).
        rest_q: the null-space posture, also where the default B_d is computed.
    """

    def __init__(self, model: mujoco.MjModel, data: mujoco.MjData, site_id: int,
                 config: PegInHoleConfig, rest_q: np.ndarray) -> None:
        self._m, self._d, self._site = model, data, site_id
        self._n_substeps = config.n_substeps
        self._rest_q = rest_q
        self._nullspace_kp = config.arm_nullspace_kp
        self._nullspace_kd = 2.0 * math.sqrt(config.arm_nullspace_kp)
        self._log_scale = math.log(config.arm_stiffness_scale_max)
        self._jac = np.zeros((6, model.nv))
        self._jac_minv = np.zeros((6, model.nv))
        self._quat = np.zeros(4)
        self._quat_site = np.zeros(4)
        self._quat_error = np.zeros(4)
        self._error = np.zeros(6)
        self._start = np.zeros(6)
        self._goal = np.zeros(6)
        self._equilibrium = np.zeros(6)
        self._increment = np.zeros(6)
        self._arm_jac = np.zeros((6, 6))
        self._projector = np.zeros((6, 6))
        self._velocity = np.zeros(6)
        self._inv_control_dt = 1.0 / config.control_timestep_s
        self._ctrl = data.ctrl[:6]
        self.stiffness0 = np.array(config.arm_stiffness, dtype=float)
        self.damping0 = (np.array(config.arm_damping, dtype=float)
                         if config.arm_damping is not None
                         else 2.0 * np.sqrt(self.stiffness0 * self._inertia_diagonal(rest_q)))
        self.stiffness = self.stiffness0.copy()
        self.damping = self.damping0.copy()

    def _inertia_diagonal(self, q: np.ndarray) -> np.ndarray:
        """diag(Lambda) at posture ``q`` (computed on a scratch copy of the data)."""
        d = mujoco.MjData(self._m)
        d.qpos[:6] = q
        mujoco.mj_forward(self._m, d)
        jac = np.zeros((6, self._m.nv))
        mujoco.mj_jacSite(self._m, d, jac[:3], jac[3:], self._site)
        jac_minv = np.zeros((6, self._m.nv))
        mujoco.mj_solveM(self._m, d, jac_minv, jac)
        return np.diag(np.linalg.inv(jac_minv @ jac.T))

    @property
    def goal(self) -> np.ndarray:
        """Where the equilibrium arrives at the end of this control step (site pose)."""
        return self._goal

    def reset(self, site_pose: np.ndarray) -> None:
        """Equilibrium on ``site_pose`` (position m, x-y-z angles rad); nominal stiffness."""
        self._start[:] = site_pose
        self._goal[:] = site_pose
        self._equilibrium[:] = site_pose
        self._increment[:] = 0.0
        self._velocity[:] = 0.0
        self.stiffness[:] = self.stiffness0
        self.damping[:] = self.damping0

    def set_target(self, site_pose: np.ndarray, stiffness_action: np.ndarray | None) -> None:
        """The equilibrium moves from the last goal to ``site_pose`` over the next control
        step; ``stiffness_action`` (6,) in [-1, 1] scales K_d by up to ``scale_max``^+-1 (and
        B_d by its square root, keeping the damping ratio)."""
        self._start[:] = self._goal
        self._goal[:] = site_pose
        self._equilibrium[:] = self._start
        np.subtract(self._goal, self._start, out=self._increment)
        np.multiply(self._increment, self._inv_control_dt, out=self._velocity)
        self._increment *= 1.0 / self._n_substeps
        if stiffness_action is not None:
            scale = np.exp(stiffness_action * self._log_scale)
            np.multiply(self.stiffness0, scale, out=self.stiffness)
            np.multiply(self.damping0, np.sqrt(scale), out=self.damping)

    def _refresh_jacobian(self) -> None:
        """J and the null-space projector N, once per control step (the arm moves a fraction
        of a millimetre per physics step, and this is most of the law's cost)."""
        m, d, jac = self._m, self._d, self._jac
        mujoco.mj_jacSite(m, d, jac[:3], jac[3:], self._site)
        self._arm_jac[:] = jac[:, :6]  # the site moves with the arm's joints only
        if self._nullspace_kp > 0.0:
            mujoco.mj_solveM(m, d, self._jac_minv, jac)  # rows: J M^-1
            # Regularised: at a singular posture (e.g. after MuJoCo reset a diverged state to
            # q = 0, where the wrist is singular) the projector must stay finite.
            inverse_inertia = self._jac_minv @ jac.T
            inverse_inertia.flat[::7] += 1e-6 * (inverse_inertia.trace() + 1e-12)
            jbar_t = np.linalg.solve(inverse_inertia, self._jac_minv[:, :6])  # Lambda J M^-1
            np.subtract(np.eye(6), self._arm_jac.T @ jbar_t, out=self._projector)

    def control(self, substep: int) -> None:
        """The torques for physics step ``substep`` of the control step (fresh kinematics)."""
        d, site = self._d, self._site
        if substep == 0:
            self._refresh_jacobian()
        x_e = self._equilibrium
        x_e += self._increment
        error = self._error
        np.subtract(x_e[:3], d.site_xpos[site], out=error[:3])
        mujoco.mju_euler2Quat(self._quat, x_e[3:], "xyz")
        mujoco.mju_mat2Quat(self._quat_site, d.site_xmat[site])
        mujoco.mju_negQuat(self._quat_site, self._quat_site)
        mujoco.mju_mulQuat(self._quat_error, self._quat, self._quat_site)
        mujoco.mju_quat2Vel(error[3:], self._quat_error, 1.0)  # world-frame rotation vector
        qvel = d.qvel[:6]
        jac = self._arm_jac
        force = self.stiffness * error + self.damping * (self._velocity - jac @ qvel)
        tau = jac.T @ force
        tau += d.qfrc_bias[:6]
        tau -= d.qfrc_gravcomp[:6]
        if self._nullspace_kp > 0.0:
            posture = self._nullspace_kp * (self._rest_q - d.qpos[:6]) - self._nullspace_kd * qvel
            tau += self._projector @ posture
        self._ctrl[:] = tau
