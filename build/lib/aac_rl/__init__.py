"""aac_rl: deep RL for contact-rich robotic assembly.

Subpackages:
    envs        peg-in-hole simulators (dm_control composer tasks exposed as TorchRL envs)
    objectives  AACLoss and its critic-snapshot updater (TorchRL ``LossModule``)
    agents      networks and the DDPG / TD3 / AAC agent builders
    hrl         adInfoHRL: the composite option actor and its loss
    train       the trainer behind the ``aac-rl`` CLI
"""

import os

# dm_control picks its OpenGL backend at import time; headless machines need EGL.
os.environ.setdefault("MUJOCO_GL", "egl")

__version__ = "0.1.0"
