"""`load_model` reads a model zip's data without unpickling: crafted payloads never run."""

import base64
import contextlib
import json
import os
import pickle
import re
import zipfile

import numpy as np
import pytest
from stable_baselines3 import PPO

from perlin_rl.sb3 import UntrustedEntryError, load_model, make_model

from .helpers import pendulum_vec


class _TouchesAMarker:
    """What an attacker puts in a model's data: unpickling it runs a shell command."""

    def __init__(self, marker: str) -> None:
        self.marker = marker

    def __reduce__(self):
        return os.system, (f"touch {self.marker}",)


def _saved(tmp_path, algo: str = "PPO", **kwargs) -> tuple:
    kwargs = {"n_steps": 8, "batch_size": 16, **kwargs} if algo == "PPO" else kwargs
    model = make_model(algo, pendulum_vec([6, 6]), noise="perlin", seed=0, **kwargs)
    model.learn(16)
    path = tmp_path / "model.zip"
    model.save(path)
    return model, path


def _edit_data(path, edit) -> None:
    with zipfile.ZipFile(path) as archive:
        files = {name: archive.read(name) for name in archive.namelist()}
    data = json.loads(files["data"])
    edit(data)
    files["data"] = json.dumps(data).encode()
    with zipfile.ZipFile(path, "w") as archive:
        for name, content in files.items():
            archive.writestr(name, content)


def _payload(marker) -> str:
    return base64.b64encode(pickle.dumps(_TouchesAMarker(str(marker)))).decode()


def test_the_crafted_payload_runs_on_ppo_load(tmp_path):
    # The threat is real: SB3's own load unpickles the clip_range entry.
    _, path = _saved(tmp_path)
    marker = tmp_path / "pwned"
    _edit_data(path, lambda data: data["clip_range"].update({":serialized:": _payload(marker)}))
    with contextlib.suppress(Exception):  # the payload is no schedule; it ran before failing
        PPO.load(path, env=pendulum_vec([6, 6]))
    assert marker.exists()


def test_a_payload_beside_a_constant_schedule_runs_nothing(tmp_path):
    model, path = _saved(tmp_path)
    marker = tmp_path / "pwned"
    _edit_data(path, lambda data: data["clip_range"].update({":serialized:": _payload(marker)}))
    loaded = load_model(path, env=pendulum_vec([6, 6]))
    assert not marker.exists()
    assert loaded.clip_range(1.0) == pytest.approx(0.2)
    # The weights and the noise streams are the saved ones: the same next actions.
    obs = loaded.get_env().reset()
    model.set_env(pendulum_vec([6, 6]))
    model.get_env().reset()
    for _ in range(3):
        expected, _ = model.predict(obs, deterministic=False)
        actions, _ = loaded.predict(obs, deterministic=False)
        np.testing.assert_array_equal(actions, expected)
    state, saved = loaded.policy.get_extra_state(), model.policy.get_extra_state()
    assert json.loads(state["json"])["seed"] == json.loads(saved["json"])["seed"]


@pytest.mark.parametrize("entry", ["clip_range", "evil", "action_space", "policy_class"])
def test_a_payload_without_plain_values_is_refused_naming_its_entry(tmp_path, entry):
    _, path = _saved(tmp_path)
    marker = tmp_path / "pwned"

    def craft(data):
        data[entry] = {":type:": "<class 'builtins.object'>", ":serialized:": _payload(marker)}

    _edit_data(path, craft)
    env = None if entry == "action_space" else pendulum_vec([6, 6])
    with pytest.raises(UntrustedEntryError, match=f"entry {entry!r} of the model's data") as caught:
        load_model(path, env=env)
    assert caught.value.entry == entry and "\n" not in str(caught.value)
    assert not marker.exists()


def test_without_an_env_the_spaces_are_rebuilt_from_their_bounds(tmp_path):
    model, path = _saved(tmp_path)
    loaded = load_model(path)
    assert loaded.action_space == model.action_space
    assert loaded.observation_space == model.observation_space
    obs = np.zeros((1, 3), dtype=np.float32)
    np.testing.assert_array_equal(
        loaded.predict(obs, deterministic=True)[0], model.predict(obs, deterministic=True)[0]
    )


def test_sac_loads_with_its_noisy_policy(tmp_path):
    model, path = _saved(tmp_path, "SAC", learning_starts=0, buffer_size=100, batch_size=8)
    with pytest.raises(UntrustedEntryError, match=re.escape("entry 'train_freq'")):
        load_model(path, env=pendulum_vec([6, 6]), algo="SAC")
    given = {"train_freq": (1, "step")}
    loaded = load_model(path, env=pendulum_vec([6, 6]), algo="SAC", custom_objects=given)
    assert type(loaded.policy) is type(model.policy)
    assert loaded.train_freq == model.train_freq


def test_a2c_policy_kwargs_with_an_optimizer_class_are_rebuilt(tmp_path):
    import torch as th

    model = make_model("A2C", pendulum_vec([6, 6]), noise="pink", seed=0)
    path = tmp_path / "a2c.zip"
    model.save(path)
    loaded = load_model(path, env=pendulum_vec([6, 6]), algo="A2C")
    assert loaded.policy_kwargs["optimizer_class"] is th.optim.RMSprop
    assert loaded.policy_kwargs["noise"] == "pink"
    assert loaded.policy_kwargs["optimizer_kwargs"] == model.policy_kwargs["optimizer_kwargs"]


def test_policy_kwargs_naming_a_class_elsewhere_are_refused(tmp_path):
    model = make_model("A2C", pendulum_vec([6, 6]), noise="pink", seed=0)
    path = tmp_path / "a2c.zip"
    model.save(path)
    _edit_data(path, lambda data: data["policy_kwargs"].update(optimizer_class="<class 'os.X'>"))
    with pytest.raises(UntrustedEntryError, match=r"entry 'policy_kwargs'.*a class of os"):
        load_model(path, env=pendulum_vec([6, 6]), algo="A2C")


def test_a_non_constant_schedule_is_refused(tmp_path):
    _, path = _saved(tmp_path, clip_range=lambda progress: 0.2 * progress)
    with pytest.raises(UntrustedEntryError, match=re.escape("'clip_range'")):
        load_model(path, env=pendulum_vec([6, 6]))


def test_a_file_that_is_not_a_model_zip_is_one_line(tmp_path):
    path = tmp_path / "model.zip"
    path.write_bytes(b"not a zip")
    with pytest.raises(ValueError, match="is not a readable SB3 model zip"):
        load_model(path)
