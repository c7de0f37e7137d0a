"""wolfvla: whole-body humanoid locomotion learned from optimal control.

The package follows the pipeline: ``robot`` -> ``ocp`` -> ``sim`` -> ``instructions``
-> ``dataset`` -> ``policy`` -> ``env``/``benchmark`` -> ``reports``.
"""

import os

# Headless rendering (Mesa EGL works on CPU machines) and one OpenMP thread per
# process: parallelism comes from worker processes (on the project's 2-core machine two
# OpenMP threads made an OCP solve at most 10% faster when the machine was idle and 7x
# slower when the other core was busy). Set before the engines load.
os.environ.setdefault("MUJOCO_GL", "egl")
os.environ.setdefault("PYOPENGL_PLATFORM", os.environ["MUJOCO_GL"])
for _threads in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_threads, "1")
os.environ.setdefault("SVT_LOG", "1")  # the AV1 encoder of LeRobot's videos: errors only

__version__ = "0.1.0"

from wolfvla.env.registration import register as _register_environments  # noqa: E402

_register_environments()  # gym.make("wolfvla/WalkForward-v0") works after ``import wolfvla``
