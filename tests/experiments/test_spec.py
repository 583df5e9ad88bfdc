"""A preset is validated as a whole, and every mistake names its field."""

import pytest

from aac_rl.experiments.spec import SuiteConfig, SuiteSpec


def preset(**changes):
    data = {
        "name": "demo",
        "algorithms": {"td3": ["algo=td3"], "aac_k2": ["algo=aac", "algo.num_snapshots=2"]},
        "tasks": ["single"],
        "settings": ["f05_c1", "f10_c1"],
        "seeds": [0, 1],
        "frames": 1000,
        "transfers": [{"name": "to_dual", "source": {"task": "single", "setting": "f05_c1"},
                       "target": {"task": "dual", "setting": "f05_c1"}}],
    }
    data.update(changes)
    return data


def test_valid_preset_keeps_its_order_and_defaults():
    spec = SuiteSpec.from_dict(preset())
    assert list(spec.algorithms) == ["td3", "aac_k2"]
    assert [c.label for c in spec.curves] == ["single_f05_c1", "single_f10_c1"]
    assert spec.transfers[0].figure == "to_dual"  # a transfer is its own figure by default
    assert spec.transfer_frames == 50_000 and spec.transfer_modes == ("test", "retrain")


@pytest.mark.parametrize(
    ("changes", "message"),
    [
        ({"colour": "red"}, r"unknown key\(s\) \['colour'\] in experiment"),
        ({"frames": 0}, r"experiment.frames=0 is invalid"),
        ({"seeds": [0, 0]}, r"experiment.seeds has duplicates"),
        ({"seeds": [-1]}, r"experiment.seeds must be a non-empty list of ints >= 0"),
        ({"algorithms": {}}, r"experiment.algorithms must be a non-empty mapping"),
        ({"algorithms": {"a/b": ["algo=td3"]}}, r"experiment.algorithms key='a/b' is invalid"),
        ({"algorithms": {"td3": ["algo"]}}, r"'algo' is not a key=value override"),
        ({"algorithms": {"td3": ["algo=td3", "seed=3"]}}, r"sets 'seed', which the suite sets"),
        ({"overrides": ["algo=ddpg"]}, r"experiment.overrides: 'algo=ddpg' sets 'algo'"),
        ({"overrides": ["env.friction=2"]}, r"sets 'env.friction'"),
        ({"settings": []}, r"learning curves need both"),
        ({"tasks": [], "settings": [], "transfers": []}, r"the suite would run nothing"),
        ({"transfers": [{"name": "x", "source": {"task": "single", "setting": "f05_c1"},
                         "target": {"task": "single", "setting": "f05_c1"}}]},
         r"experiment.transfers\[0\]: source and target are both single_f05_c1"),
        ({"transfers": [{"name": "x", "source": {"task": "single"},
                         "target": {"task": "dual", "setting": "f05_c1"}}]},
         r"experiment.transfers\[0\].source is missing key\(s\) \['setting'\]"),
        ({"transfers": [{"name": "x", "source": {"task": "single", "setting": "f05_c1"},
                         "target": {"task": "dual", "setting": "f05_c1"},
                         "algorithms": ["td3", "sac"]}]},
         r"experiment.transfers\[0\].algorithms: \['sac'\] not in experiment.algorithms"),
        ({"transfers": [{"name": "x", "source": {"task": "single", "setting": "f05_c1"},
                         "target": {"task": "dual", "setting": "f05_c1"},
                         "retrain_overrides": ["setting=f05_c05"]}]},
         r"experiment.transfers\[0\].retrain_overrides: 'setting=f05_c05' sets 'setting'"),
        ({"transfers": [{"name": "x", "source": {"task": "single", "setting": "f05_c1"},
                         "target": {"task": "dual", "setting": "f05_c1"},
                         "retrain_overrides": ["env.hole_noise_mm=1"]}]},
         r"retrain_overrides: \['env.hole_noise_mm=1'\] changes the env; the target is dual"),
        ({"transfer_modes": ["test", "scratch"]},
         r"experiment.transfer_modes=\['test', 'scratch'\] is invalid: .*\['test', 'retrain'\]"),
        ({"transfer_modes": []}, r"experiment.transfer_modes=\[\] is invalid"),
    ],
)
def test_bad_preset_names_the_field(changes, message):
    with pytest.raises(ValueError, match=message):
        SuiteSpec.from_dict(preset(**changes))


def test_duplicate_transfer_names_are_rejected():
    transfer = preset()["transfers"][0]
    with pytest.raises(ValueError, match="names must be unique"):
        SuiteSpec.from_dict(preset(transfers=[transfer, transfer]))


def test_a_selection_keeps_the_chosen_algorithms_in_the_presets_order_and_their_transfers():
    source, target = {"task": "single", "setting": "f05_c1"}, {"task": "dual", "setting": "f05_c1"}
    spec = SuiteSpec.from_dict(preset(
        algorithms={"td3": ["algo=td3"], "aac_k2": ["algo=aac"], "ddpg": ["algo=ddpg"]},
        transfers=[{"name": "every", "source": source, "target": target},
                   {"name": "td3_only", "source": source, "target": target, "algorithms": ["td3"]},
                   {"name": "both", "source": source, "target": target,
                    "algorithms": ["td3", "aac_k2"]}]))
    part = spec.select(["ddpg", "aac_k2"])
    assert list(part.algorithms) == ["aac_k2", "ddpg"]
    assert part.algorithms["ddpg"] == ("algo=ddpg",)
    assert [(t.name, t.algorithms) for t in part.transfers] == [
        ("every", ()), ("both", ("aac_k2",))]
    assert part.curves == spec.curves and part.claims == spec.claims
    assert spec.select(list(spec.algorithms)) == spec


@pytest.mark.parametrize(
    ("labels", "message"),
    [(["sac"], r"algorithms=\['sac'\] is invalid: \['sac'\]; allowed: a non-empty list of "
               r"experiment.algorithms \['td3', 'aac_k2'\]"),
     ([], r"algorithms=\[\] is invalid: empty"),
     ("td3", r"algorithms must be a list, got 'td3'")],
)
def test_a_bad_selection_names_the_field_and_the_labels(labels, message):
    with pytest.raises(ValueError, match=message):
        SuiteSpec.from_dict(preset()).select(labels)


def test_a_selection_that_leaves_a_transfer_only_suite_nothing_to_run_is_refused():
    spec = SuiteSpec.from_dict(preset(tasks=[], settings=[], transfers=[
        {"name": "x", "source": {"task": "single", "setting": "f05_c1"},
         "target": {"task": "dual", "setting": "f05_c1"}, "algorithms": ["td3"]}]))
    assert [t.name for t in spec.select(["td3"]).transfers] == ["x"]
    with pytest.raises(ValueError, match=r"algorithms=\['aac_k2'\]: .* it would run nothing"):
        spec.select(["aac_k2"])


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [({"jobs": 0}, "jobs=0 is invalid"), ({"backend": "slurm"}, "backend='slurm' is invalid"),
     ({"threads_per_job": 0}, "threads_per_job=0"), ({"output_dir": ""}, "output_dir"),
     ({"keep_checkpoints": "no"}, "keep_checkpoints must be true or false, got 'no'")],
)
def test_bad_suite_config_names_the_field(kwargs, message):
    with pytest.raises(ValueError, match=message):
        SuiteConfig(**{"output_dir": "out", **kwargs})
