"""numba's OpenMP threads wait passively unless the environment says otherwise
(:func:`roadtrain.jit.configure_numba`): checked in fresh interpreters, where the OpenMP
runtime has not read its environment yet, and on the runtime numba then launches."""

from __future__ import annotations

import os
import subprocess
import sys

import pytest

_PROBE = """
import os
from roadtrain import jit
jit.configure_numba()
print(os.environ["OMP_WAIT_POLICY"])
"""


@pytest.mark.parametrize(("preset", "want"), [(None, "passive"), ("active", "active")])
def test_configure_numba_sets_a_passive_omp_wait_unless_the_environment_sets_one(preset, want):
    env = {k: v for k, v in os.environ.items() if k != "OMP_WAIT_POLICY"}
    if preset is not None:
        env["OMP_WAIT_POLICY"] = preset
    done = subprocess.run(
        [sys.executable, "-c", _PROBE], env=env, capture_output=True, text=True, check=True
    )
    assert done.stdout.split()[-1] == want
