import re
from pathlib import Path

import pytest

from perlin_rl.experiments.config.documents import config_hash
from perlin_rl.experiments.config.parsing import (
    apply_assignments,
    build_sweep_config,
    load_yaml,
    validate,
)
from perlin_rl.experiments.config.run_config import RunConfig
from perlin_rl.experiments.config.sweep_config import SweepConfig

GRID = {"envs": ["MountainCarContinuous-v0"], "noises": ["perlin", "white"], "seeds": 2}


def test_assignments_nest_and_parse_yaml_values():
    parsed = apply_assignments(
        {},
        ["eval_every=500", "algo_kwargs.n_steps=64", "algo_kwargs.policy_kwargs.net_arch=[32, 32]"],
    )
    assert parsed == {
        "eval_every": 500,
        "algo_kwargs": {"n_steps": 64, "policy_kwargs": {"net_arch": [32, 32]}},
    }
    with pytest.raises(ValueError, match="--set expects key=value, got 'eval_every'"):
        apply_assignments({}, ["eval_every"])


def test_file_then_flags_then_set(tmp_path):
    path = tmp_path / "s.yaml"
    path.write_text("suites: [mountaincar]\nnoises: [perlin]\nseeds: 5\ntimesteps: 100\n")
    config = build_sweep_config(path, {"seeds": 3, "timesteps": None}, ["timesteps=7"])
    assert config.seeds == [0, 1, 2]
    assert config.timesteps == 7
    assert config.all_envs() == ["mountaincar/MountainCarContinuous-v0"]


def test_the_grid_is_seed_then_env_then_noise():
    config = validate(SweepConfig, {**GRID, "seeds": [3, 5]})
    ids = [run.run_id for run in config.runs()]
    assert ids == [
        "MountainCarContinuous-v0:perlin:3",
        "MountainCarContinuous-v0:white:3",
        "MountainCarContinuous-v0:perlin:5",
        "MountainCarContinuous-v0:white:5",
    ]


def test_samples_reading_sets_the_per_env_n_steps():
    total = validate(RunConfig, {"env": "MountainCarContinuous-v0", "noise": "white", "seed": 0})
    per_env = validate(
        RunConfig,
        {"env": "MountainCarContinuous-v0", "noise": "white", "seed": 0, "samples": "per_env"},
    )
    assert total.resolved_algo_kwargs()["n_steps"] == 512
    assert per_env.resolved_algo_kwargs()["n_steps"] == 2048
    assert per_env.resolved()["config"]["samples"] == "per_env"
    assert config_hash(per_env.resolved()) != config_hash(total.resolved())


def test_unknown_samples_reading_names_the_readings():
    with pytest.raises(
        ValueError, match="unknown samples reading 'per-env'; choose one of: total, per_env"
    ):
        validate(SweepConfig, {**GRID, "samples": "per-env"})


def test_noise_arms_of_one_kind_with_parameters():
    noises = ["white", {"name": "perlin-slow", "kind": "perlin", "noise_kwargs": {"k_speed": 0.05}}]
    config = validate(SweepConfig, {**GRID, "noises": noises})
    run = config.runs()[-1]
    assert run.noise.name == "perlin-slow"
    assert run.resolved_noise_kwargs() == {"k_speed": 0.05}


def test_resolved_config_holds_the_preset_and_overrides():
    run = validate(
        RunConfig,
        {
            "env": "MountainCarContinuous-v0",
            "noise": "perlin",
            "seed": 0,
            "algo_kwargs": {"batch_size": 64, "policy_kwargs": {"net_arch": [8]}},
        },
    )
    resolved = run.resolved()
    assert resolved["suite"] == "mountaincar"
    assert resolved["ppo"]["n_steps"] == 512  # table 1: 2048 samples over 4 envs
    assert resolved["ppo"]["batch_size"] == 64
    assert resolved["ppo"]["policy_kwargs"]["net_arch"] == [8]
    assert resolved["ppo"]["policy_kwargs"]["activation_fn"] == "torch.nn.modules.activation.Tanh"
    assert resolved["noise_kwargs"] == {"k_speed": 0.33}


def test_the_hash_is_stable_and_sensitive():
    assert config_hash({"a": 1, "b": [1, 2]}) == config_hash({"b": [1, 2], "a": 1})
    assert config_hash({"a": 1}) != config_hash({"a": 2})
    one = validate(SweepConfig, GRID).model_dump(mode="json")
    two = validate(SweepConfig, dict(reversed(GRID.items()))).model_dump(mode="json")
    assert config_hash(one) == config_hash(two)


def test_env_kwargs_reach_every_run_and_stay_out_of_the_json_while_empty():
    # Left out while empty: the sweep and run hashes of stores made before env_kwargs existed
    # stay what they were (tests/experiments/test_committed_stores.py resumes them).
    plain = validate(SweepConfig, GRID)
    assert "env_kwargs" not in plain.model_dump(mode="json")
    assert "env_kwargs" not in plain.runs()[0].resolved()["config"]
    slow = validate(SweepConfig, {**GRID, "env_kwargs": {"goal_velocity": 0.1}})
    assert slow.model_dump(mode="json")["env_kwargs"] == {"goal_velocity": 0.1}
    assert all(run.env_kwargs == {"goal_velocity": 0.1} for run in slow.runs())
    assert slow.runs()[0].resolved()["config"]["env_kwargs"] == {"goal_velocity": 0.1}
    assert config_hash(slow.model_dump(mode="json")) != config_hash(plain.model_dump(mode="json"))


@pytest.mark.parametrize(
    ("changes", "message"),
    [
        ({"eval_evry": 5}, "unknown config key 'eval_evry'; choose one of: timesteps, n_envs"),
        ({"n_steps": 5}, "PPO arguments go under algo_kwargs, e.g. algo_kwargs.n_steps"),
        ({"noises": ["perlinn"]}, "unknown noise 'perlinn'; choose one of: white, perlin"),
        ({"suites": ["dmcc"]}, "unknown suite 'dmcc'; choose one of: mountaincar"),
        ({"envs": ["Nope-v0"]}, "unknown env 'Nope-v0'; use a gymnasium id, 'module:EnvId'"),
        ({"envs": ["HalfCheetah-v9"]}, "(did you mean HalfCheetah-v5, HalfCheetah-v4"),
        ({"envs": ["nope:X-v0"]}, "unknown env 'nope:X-v0': cannot import 'nope'"),
        ({"algo_kwargs": {"n_steps": -4}}, "algo_kwargs.n_steps must be an int > 0, got -4"),
        ({"algo_kwargs": {"batch_size": 1}}, "algo_kwargs.batch_size must be an int > 1, got 1"),
        ({"algo_kwargs": {"gamma": 1.5}}, "algo_kwargs.gamma must be a number in [0, 1]"),
        ({"algo_kwargs": {"n_steps": 1}, "n_envs": 1}, "n_steps * n_envs must be > 1"),
        ({"timesteps": 1.5e3 + 0.5}, "bad value 1500.5 for config key 'timesteps'"),
        ({"seeds": 0}, "the number of seeds must be in 1..100000, got 0"),
        (
            {"timesteps": 1e30},
            "timesteps: 1,000,000,000,000,000,019,884,624,838,656 steps is beyond",
        ),
        ({"eval_every": 10**13}, "give at most 1,000,000,000,000 (10^12"),
        ({"seeds": [1, -1]}, "seed -1 is out of range; seeds must be in 0..4294967295"),
        ({"seeds": [1, 1]}, "seeds must be distinct"),
        ({"seeds": [2**32]}, "seed 4294967296 is out of range"),
        ({"seeds": [99999999999999999999]}, "seed 99999999999999999999 is out of range"),
        ({"seeds": 10**20}, "the number of seeds must be in 1..100000"),
        ({"timesteps": 0}, "bad value 0 for config key 'timesteps'"),
        ({"n_envs": -1}, "bad value -1 for config key 'n_envs'"),
        ({"algo_kwargs": {"n_step": 5}}, "unknown PPO argument 'n_step'; choose one of:"),
        ({"algo_kwargs": {"policy_kwargs": {"netarch": []}}}, "unknown policy argument"),
        ({"noises": [{"kind": "perlin", "noise_kwargs": {"speed": 1}}]}, "speed"),
        ({"noises": [{"kind": "gsde", "noise_kwargs": {"k_speed": 1}}]}, "sde_sample_freq"),
        ({"noises": ["white", "white"]}, "noise names must be distinct"),
        (
            {"env_kwargs": {"goal_velocty": 0.1}},
            "env 'MountainCarContinuous-v0' takes no env_kwarg 'goal_velocty'; choose one of: "
            "render_mode, goal_velocity, max_episode_steps",
        ),
    ],
)
def test_bad_values_name_the_key_and_the_choices(changes, message):
    with pytest.raises(ValueError, match=re.escape(message)) as caught:
        validate(SweepConfig, {**GRID, **changes})
    assert "\n" not in str(caught.value)


def test_a_bad_yaml_file_is_one_line_error(tmp_path):
    path = tmp_path / "s.yaml"
    path.write_text("noises: [perlin\n")
    with pytest.raises(ValueError, match="is not valid YAML"):
        build_sweep_config(path)
    with pytest.raises(ValueError, match="cannot read config"):
        build_sweep_config(tmp_path / "missing.yaml")


def test_unknown_env_errors_are_short_and_list_the_suites():
    from perlin_rl.envs import SUITES

    with pytest.raises(ValueError) as caught:
        validate(SweepConfig, {**GRID, "envs": ["Nope-v0"]})
    message = str(caught.value)
    assert len(message) < 300 and message.endswith(f"choose one of the suites: {', '.join(SUITES)}")


def test_module_env_ids_are_accepted_like_make_env_does():
    config = validate(SweepConfig, {**GRID, "envs": ["gymnasium_robotics:FetchReach-v4"]})
    assert config.runs()[0].suite == "base"


def test_indexed_set_keys_reach_a_noise_arm_given_by_flag_or_file(tmp_path):
    config = build_sweep_config(
        None,
        {"envs": ["MountainCarContinuous-v0"], "noises": ["perlin", "white"], "seeds": 1},
        ["noises.0.noise_kwargs.k_speed=0.1"],
    )
    assert [(n.name, n.kind, n.noise_kwargs) for n in config.noises] == [
        ("perlin", "perlin", {"k_speed": 0.1}),
        ("white", "white", {}),
    ]
    assert config.runs()[0].resolved_noise_kwargs() == {"k_speed": 0.1}
    with pytest.raises(ValueError, match="'2' is not an index of a list of 2 items; choose one"):
        build_sweep_config(None, {"noises": ["perlin", "white"]}, ["noises.2.kind=ou"])


def test_whole_number_floats_are_steps():
    config = validate(SweepConfig, {**GRID, "timesteps": 1e5, "eval_every": "2e3"})
    assert (config.timesteps, config.eval_every) == (100_000, 2000)


def test_the_noisy_policys_std_is_a_policy_argument_but_not_for_gsde():
    base = {"envs": ["MountainCarContinuous-v0"], "seeds": 1}
    softplus = {"algo_kwargs": {"policy_kwargs": {"std": "softplus"}}}
    sweep = build_sweep_config(values={**base, "noises": ["perlin", "pink"], **softplus})
    assert sweep.runs()[0].resolved()["ppo"]["policy_kwargs"]["std"] == "softplus"
    with pytest.raises(ValueError, match="policy argument 'std' is one of the noisy policy's"):
        build_sweep_config(values={**base, "noises": ["perlin", "gsde"], **softplus})
    with pytest.raises(ValueError, match="unknown std 'state'; choose one of: sb3, softplus"):
        build_sweep_config(
            values={
                **base,
                "noises": ["perlin"],
                "algo_kwargs": {"policy_kwargs": {"std": "state"}},
            }
        )


def test_every_committed_experiment_config_validates():
    paths = sorted(Path(__file__).parents[3].glob("experiments/*.yaml"))
    assert paths
    for path in paths:
        assert build_sweep_config(path).runs(), path


@pytest.mark.parametrize(
    ("text", "message"),
    [
        ("seeds: 1\nseeds: 2\n", "duplicate key 'seeds' on line 2 (first on line 1)"),
        ("noises: [white]\nalgo_kwargs:\n  n_steps: 8\n  n_steps: 16\n", "'n_steps' on line 4"),
        ("algo_kwargs: {gamma: 0.9, gamma: 0.99}\n", "duplicate key 'gamma' on line 1"),
    ],
)
def test_a_yaml_config_with_a_duplicate_key_is_refused(tmp_path, text, message):
    path = tmp_path / "sweep.yaml"
    path.write_text(text)
    with pytest.raises(ValueError, match=re.escape(message)) as caught:
        load_yaml(path)
    assert str(path) in str(caught.value) and "\n" not in str(caught.value)


def test_a_set_value_with_a_duplicate_key_is_refused():
    with pytest.raises(ValueError, match=re.escape("duplicate key 'pi' on line 1")):
        apply_assignments({}, ["algo_kwargs.policy_kwargs.net_arch={pi: [8], pi: [16]}"])


@pytest.mark.parametrize(
    ("policy_kwargs", "message"),
    [
        (
            {"activation_fn": "os.system"},
            "unknown policy_kwargs.activation_fn 'os.system'; choose one of: tanh, relu, elu",
        ),
        ({"activation_fn": "Tanh"}, "unknown policy_kwargs.activation_fn 'Tanh'"),
        ({"optimizer_class": "lbfgs"}, "unknown policy_kwargs.optimizer_class 'lbfgs'"),
        ({"features_extractor_class": "x"}, "choose one of: flatten, nature_cnn, combined"),
        ({"net_arch": [64, "a"]}, "policy_kwargs.net_arch must be a list of layer sizes > 0"),
        ({"net_arch": {"pi": [8], "q": [8]}}, "policy_kwargs.net_arch must be"),
        ({"ortho_init": "yes"}, "policy_kwargs.ortho_init must be true or false, got 'yes'"),
        ({"log_std_init": "0"}, "policy_kwargs.log_std_init must be a number"),
        ({"optimizer_kwargs": [1]}, "policy_kwargs.optimizer_kwargs must be a mapping"),
    ],
)
def test_policy_kwargs_are_checked_against_what_sb3_takes(policy_kwargs, message):
    raw = {**GRID, "algo_kwargs": {"policy_kwargs": policy_kwargs}}
    with pytest.raises(ValueError, match=re.escape(message)) as caught:
        validate(SweepConfig, raw)
    assert "\n" not in str(caught.value)


def test_class_names_of_policy_kwargs_become_the_classes():
    import torch as th

    policy = {"activation_fn": "relu", "optimizer_class": "adamw", "net_arch": {"pi": [8]}}
    config = validate(SweepConfig, {**GRID, "algo_kwargs": {"policy_kwargs": policy}})
    resolved = config.runs()[0].resolved_algo_kwargs()["policy_kwargs"]
    assert resolved["activation_fn"] is th.nn.ReLU
    assert resolved["optimizer_class"] is th.optim.AdamW
    # The config keeps the names, so its JSON (and the sweep hash) is plain text.
    assert config.model_dump(mode="json")["algo_kwargs"]["policy_kwargs"]["activation_fn"] == "relu"
    # The preset's own class and its name resolve to the same run.
    same = validate(
        SweepConfig, {**GRID, "algo_kwargs": {"policy_kwargs": {"activation_fn": "tanh"}}}
    )
    assert (
        same.runs()[0].resolved()["ppo"] == validate(SweepConfig, GRID).runs()[0].resolved()["ppo"]
    )


def test_a_k_speed_schedule_is_a_noise_parameter_of_a_config_and_a_bad_one_is_one_line():
    arm = {"name": "perlin-lin", "kind": "perlin", "noise_kwargs": {"k_speed": "lin_0.05_0.33"}}
    config = validate(SweepConfig, {**GRID, "noises": [arm]})
    assert config.runs()[0].resolved_noise_kwargs() == {"k_speed": "lin_0.05_0.33"}
    bad = {**arm, "noise_kwargs": {"k_speed": "lin_0.05"}}
    with pytest.raises(ValueError, match=re.escape("got 'lin_0.05'")) as caught:
        validate(SweepConfig, {**GRID, "noises": [bad]})
    assert "\n" not in str(caught.value)
