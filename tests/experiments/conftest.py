import pytest
from synthetic_suite import write_synthetic_suite

from aac_rl.experiments.spec import SuiteSpec


@pytest.fixture
def small_spec():
    return SuiteSpec.from_dict({
        "name": "synthetic",
        "algorithms": {"td3": ["algo=td3"], "aac_k2": ["algo=aac", "algo.num_snapshots=2"]},
        "tasks": ["single"],
        "settings": ["f05_c1", "f10_c1"],
        "seeds": [0, 1, 2],
        "frames": 1000,
        "transfer_frames": 500,
        "transfers": [{"name": "to_dual", "source": {"task": "single", "setting": "f05_c1"},
                       "target": {"task": "dual", "setting": "f05_c1"}}],
    })


@pytest.fixture
def synthetic_suite(tmp_path, small_spec):
    """``small_spec``'s suite folder with made-up evaluations (:func:`write_synthetic_suite`)."""
    return write_synthetic_suite(small_spec, tmp_path)
