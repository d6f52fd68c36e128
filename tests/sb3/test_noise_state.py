"""The noise state inside policy.pth: plain tensors and JSON, every part checked on load."""

import io
import os
import pickle
import zipfile

import numpy as np
import pytest
import torch as th
from stable_baselines3 import PPO

from perlin_rl.noise import make_noise
from perlin_rl.sb3 import NoiseProgressCallback, load_model, make_model
from perlin_rl.sb3.noise_state import decode_streams_state, encode_streams_state

from .helpers import pendulum_vec


class _RunsACommand:
    """What an attacker would put in a model file: unpickling it runs a shell command."""

    def __init__(self, marker: str) -> None:
        self.marker = marker

    def __reduce__(self):
        return os.system, (f"touch {self.marker}",)


def _model(noise: str = "perlin") -> PPO:
    model = make_model("PPO", pendulum_vec([6, 6]), noise=noise, seed=0, n_steps=8, batch_size=16)
    return model.learn(16)


def _replace_extra_state(path, extra) -> None:
    with zipfile.ZipFile(path) as archive:
        files = {name: archive.read(name) for name in archive.namelist()}
    weights = th.load(io.BytesIO(files["policy.pth"]), weights_only=True)
    weights["_extra_state"] = extra
    buffer = io.BytesIO()
    th.save(weights, buffer)
    files["policy.pth"] = buffer.getvalue()
    with zipfile.ZipFile(path, "w") as archive:
        for name, data in files.items():
            archive.writestr(name, data)


def test_a_crafted_pickle_in_policy_pth_is_refused_and_runs_nothing(tmp_path):
    path, marker = tmp_path / "model.zip", tmp_path / "pwned"
    _model().save(path)
    payload = pickle.dumps(_RunsACommand(str(marker)))
    _replace_extra_state(path, th.frombuffer(bytearray(payload), dtype=th.uint8))
    with pytest.raises(ValueError, match="noise state is invalid: expected a dict of JSON"):
        PPO.load(path, env=pendulum_vec([6, 6]))
    assert not marker.exists()


def test_the_state_is_json_and_tensors_and_round_trips(tmp_path):
    model = _model("pink")
    extra = model.policy.get_extra_state()
    assert isinstance(extra["json"], str)
    assert all(isinstance(v, th.Tensor) for k, v in extra.items() if k != "json")
    model.save(tmp_path / "m.zip")
    loaded = PPO.load(tmp_path / "m.zip", env=pendulum_vec([6, 6]))
    for _ in range(3):
        np.testing.assert_array_equal(
            loaded.policy.noise_streams.training.sample(),
            model.policy.noise_streams.training.sample(),
        )


@pytest.mark.parametrize(
    ("change", "message"),
    [
        (lambda e: e.update(json="{"), "its header is not JSON"),
        (lambda e: e.update(json=e["json"].replace('"perlin"', '"white"')), "of noise 'white'"),
        (lambda e: e.update(json=e["json"].replace('"seed": ', '"seed": -')), "seed must be"),
        (lambda e: e.update(json=e["json"].replace("[2, 1]", "[2, 3]")), r"shape must be \[n_envs"),
        (
            lambda e: e.update({"array.steps": e["array.steps"].float()}),
            "must be a tensor of int64",
        ),
        (lambda e: e.update({"array.steps": e["array.steps"][:1]}), r"must have shape \(2,\)"),
        (lambda e: e.pop("array.episode_seeds"), "expected arrays"),
        (lambda e: e.update({"array.evil": th.zeros(1)}), "expected arrays"),
    ],
)
def test_every_part_of_the_state_is_checked(change, message):
    streams = _model().policy.noise_streams
    extra = encode_streams_state(streams)
    decode_streams_state(dict(extra), streams)  # the untouched state loads
    change(extra)
    with pytest.raises(ValueError, match=message):
        decode_streams_state(extra, streams)


def _scheduled(k_speed) -> PPO:
    model = make_model(
        "PPO",
        pendulum_vec([50, 50]),
        noise_kwargs={"k_speed": k_speed},
        seed=0,
        n_steps=8,
        batch_size=16,
        n_epochs=1,
    )
    # Four rollouts of 2 x 8 steps in one episode: progress 0.25 at the last one's start.
    return model.learn(64, callback=NoiseProgressCallback())


def _same_stream(loaded: PPO, model: PPO) -> None:
    # The loaded training stream is where the model's was at save time (nothing drawn since).
    saved = model.policy.noise_streams.training.state_dict()
    theirs = loaded.policy.noise_streams
    for name in ("origin", "origin_step", "progress", "steps"):
        np.testing.assert_array_equal(theirs.training.state_dict()[name], saved[name])
    assert theirs.progress == 0.25
    twin = make_noise("perlin", saved["shape"], seed=0, **saved["params"])
    twin.load_state_dict(saved)
    for _ in range(3):
        np.testing.assert_array_equal(theirs.training.sample(), twin.sample())


def test_a_linear_schedule_and_its_positions_round_trip_through_both_loads(tmp_path):
    model = _scheduled("lin_0.05_0.33")
    assert model.policy.noise_streams.training.state_dict()["origin"].any()
    model.save(tmp_path / "m.zip")
    _same_stream(PPO.load(tmp_path / "m.zip", env=pendulum_vec([50, 50])), model)
    _same_stream(load_model(tmp_path / "m.zip", env=pendulum_vec([50, 50])), model)


def test_a_callable_schedule_is_saved_as_callable_and_must_be_given_again(tmp_path):
    def schedule(p):
        return 0.05 + 0.28 * (1 - p) ** 2

    model = _scheduled(schedule)
    assert '"k_speed": "callable"' in model.policy.get_extra_state()["json"]
    model.save(tmp_path / "m.zip")
    # SB3's own load unpickles policy_kwargs, the callable with them (as a callable learning
    # rate); load_model unpickles nothing, so the callable must be passed again.
    _same_stream(PPO.load(tmp_path / "m.zip", env=pendulum_vec([50, 50])), model)
    with pytest.raises(ValueError, match=r"a callable k_speed .*give policy_kwargs with it again"):
        load_model(tmp_path / "m.zip", env=pendulum_vec([50, 50]))
    again = {"noise": "perlin", "noise_kwargs": {"k_speed": schedule}}
    loaded = load_model(
        tmp_path / "m.zip", pendulum_vec([50, 50]), custom_objects={"policy_kwargs": again}
    )
    _same_stream(loaded, model)
    with pytest.raises(ValueError, match=r"of noise 'perlin' with .*'k_speed': 'callable'"):
        other = {"noise": "perlin", "noise_kwargs": {"k_speed": 0.2}}
        load_model(
            tmp_path / "m.zip", pendulum_vec([50, 50]), custom_objects={"policy_kwargs": other}
        )
