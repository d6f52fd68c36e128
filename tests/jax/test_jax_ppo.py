import io
import json
import os
import signal
import subprocess
import sys
import time
from contextlib import redirect_stderr, redirect_stdout, suppress
from pathlib import Path
from typing import NamedTuple

import numpy as np
import pytest

from perlin_rl.experiments.config.sweep_config import SweepConfig
from perlin_rl.experiments.engines.jax_engine import lane_records, policy_std, train_programs
from perlin_rl.experiments.report.writer import write_report
from perlin_rl.experiments.store.results_store import ResultsStore
from perlin_rl.experiments.sweep.runner import run_sweep
from perlin_rl.jax.ppo.algorithm import TrainStats, count_step
from perlin_rl.jax.ppo.evaluation import Evaluation
from perlin_rl.jax.ppo.trainer import (
    LanePart,
    ManyRuns,
    build_algorithm,
    lane_width,
    ppo_settings,
    train_many,
)
from perlin_rl.metrics.smoothness import jerk_order, mean_squared_jerk

ENV = "MountainCarContinuous-v0"


def test_settings_are_table_1_under_both_readings() -> None:
    total, per_env = ppo_settings("base", "total"), ppo_settings("base", "per_env")
    assert (total["num_envs"], total["num_steps"], total["num_minibatches"]) == (4, 512, 16)
    assert (per_env["num_steps"], per_env["num_minibatches"]) == (2048, 64)
    assert total["learning_rate"] == 2.5e-4 and total["clip_eps"] == 0.2
    assert total["num_epochs"] == 10 and total["gae_lambda"] == 0.95
    assert total["norm_obs"] and total["norm_reward"] and total["log_std_init"] == 0.0


def test_train_records_are_the_differences_of_the_running_totals() -> None:
    arrays = {name: np.zeros(3) for name in Evaluation._fields}
    arrays["timestep"][:] = [0, 2048, 4096]
    arrays["train_episodes"][:] = [0, 2, 2]
    arrays["train_return_sum"][:] = [0, 50, 50]
    arrays["train_successes"][:] = [0, 1, 1]
    arrays["train_jerk_sum"][:] = [0, 10, 30]
    arrays["train_jerk_count"][:] = [0, 100, 200]
    records = lane_records(Evaluation(**arrays), eval_episodes=5)
    evals = [r for r in records if r.kind == "eval"]
    train = [r for r in records if r.kind == "train"]
    assert [r.timestep for r in evals] == [0, 2048, 4096] and evals[0].episodes == 5
    assert (train[0].return_mean, train[0].success_rate, train[0].msj) == (25.0, 0.5, 0.1)
    # No episode ended in the second period: no return, but the jerk of its steps.
    assert train[1].return_mean is None and train[1].episodes == 0 and train[1].msj == 0.2


@pytest.mark.parametrize("actions_are", ["acceleration", "velocity"])
def test_training_jerks_are_the_metrics_jerks_within_episodes(actions_are: str) -> None:
    rng = np.random.default_rng(3)
    n_envs, dims, steps = 3, 2, 60
    actions = rng.normal(size=(steps, n_envs, dims)).astype(np.float32)
    dones = rng.random((steps, n_envs)) < 0.1
    order = jerk_order(actions_are)
    totals = TrainStats.start(n_envs, dims)
    for t in range(steps):
        totals = count_step(
            totals, actions[t], np.zeros(n_envs), dones[t], np.zeros(n_envs, bool), order
        )
    # The metric's jerks, episode by episode (a done step is its episode's last).
    jerk_sum, jerk_count = 0.0, 0
    for env in range(n_envs):
        ends = np.flatnonzero(dones[:, env]) + 1
        for episode in np.split(actions[:, env], ends):
            if len(episode) > order:
                n_jerks = len(episode) - order
                jerk_sum += n_jerks * mean_squared_jerk(episode, actions_are=actions_are)
                jerk_count += n_jerks
    assert int(totals.jerk_count) == jerk_count
    assert float(totals.jerk_sum) == pytest.approx(jerk_sum, rel=1e-5)


def test_the_jerk_order_is_the_envs() -> None:
    maze, _ = build_algorithm("mazes/MazeStatic-v1", ["white"], 4096, 2048)
    car, _ = build_algorithm("MountainCarContinuous-v0", ["white"], 4096, 2048)
    assert (maze.jerk_order, car.jerk_order) == (2, 1)


@pytest.mark.parametrize(
    ("change", "message"),
    [
        ({"envs": ["Pendulum-v1"]}, "no JAX version; choose one of: MountainCarContinuous-v0"),
        ({"algo_kwargs": {"n_epochs": 3}}, "choose the local or ray backend"),
        (
            {"env_kwargs": {"goal_velocity": 0.1}},
            r"of 'MountainCarContinuous-v0' takes no env_kwarg goal_velocity; choose one of: "
            r"\(none\), or the local or ray backend",
        ),
        (
            {"envs": ["mazes/MazeStatic-v1"], "env_kwargs": {"render_mode": "rgb_array"}},
            "no env_kwarg render_mode; choose one of: observe_goal, contacts, observe_velocity",
        ),
        (
            {"algo_kwargs": {"policy_kwargs": {"std": "softplus", "log_std_init": -1.0}}},
            r"algo_kwargs \['policy_kwargs.log_std_init'\] are SB3 arguments; choose the local",
        ),
    ],
)
def test_what_the_engine_cannot_run_is_refused(tmp_path: Path, change: dict, message: str) -> None:
    config = SweepConfig(**{"envs": [ENV], "noises": ["perlin"], "seeds": 1, **change})
    with pytest.raises(ValueError, match=message):
        run_sweep(config, tmp_path / "out", backend="jax")
    assert not (tmp_path / "out").exists()  # refused before the store (and its lock) exist


def _stored(out: Path) -> tuple[str | None, dict[tuple[str, str, int], dict]]:
    """Return a sweep store's engine and its records by (run id, kind, timestep)."""
    with ResultsStore.in_dir(out, readonly=True) as store:
        rows = {(r["run_id"], r["kind"], r["timestep"]): r for r in store.records()}
        assert json.loads(store.get_meta("physics") or "{}") == {ENV: "JAX (gymnasium's equations)"}
        return store.get_meta("engine"), rows


class JaxSweep(NamedTuple):
    """A finished jax sweep: its config, store, runs complete of all, printed lines, report."""

    config: SweepConfig
    out: Path
    complete_and_total: tuple[int, int]
    stdout: str
    stderr: str
    report: Path


@pytest.fixture(scope="module")
def jax_sweep(tmp_path_factory: pytest.TempPathFactory) -> JaxSweep:
    """One sweep of both programs, perlin and white on 2 seeds, then gSDE's on the same seeds.

    Compiled once per module (the engine's spawned process compiles each program): the tests
    below read its store and lines.
    """
    config = SweepConfig(
        envs=[ENV],
        noises=["perlin", "white", "gsde"],
        seeds=2,
        timesteps=4096,
        eval_every=2048,
        eval_episodes=2,
    )
    out = tmp_path_factory.mktemp("jax_sweep")
    stdout, stderr = io.StringIO(), io.StringIO()
    with redirect_stdout(stdout), redirect_stderr(stderr):
        summary = run_sweep(config, out, backend="jax")
    report = write_report(out, reps=50)
    counts = (summary.complete, summary.total)
    return JaxSweep(config, out, counts, stdout.getvalue(), stderr.getvalue(), report)


@pytest.mark.slow
def test_two_seeds_by_two_noises_train_in_one_program_into_the_store(jax_sweep: JaxSweep) -> None:
    assert jax_sweep.complete_and_total == (6, 6)
    # The size line of every backend, then compilation as a phase and a line per call, for
    # the noises' program and then gSDE's.
    assert "sweep: 6 runs (1 envs x 3 noises x 2 seeds) of 4,096 steps" in jax_sweep.stdout
    lines = [line for line in jax_sweep.stderr.splitlines() if line.startswith("jax: ")]
    assert lines[0] == f"jax: compiling {ENV} (2 noises x 2 seeds, 1 calls)"
    assert lines[1].startswith(f"jax: compiled {ENV} in ")
    assert lines[2].startswith(f"jax: {ENV} call 1/1: 4/6 runs done, ")
    assert lines[2].endswith(" steps/s") and len(lines) == 6
    assert lines[3] == f"jax: compiling {ENV} (1 noises x 2 seeds, 1 calls)"
    assert lines[5].startswith(f"jax: {ENV} call 1/1: 6/6 runs done, ")
    engine, rows = _stored(jax_sweep.out)
    assert engine == "jax"
    run = {
        (noise, seed): f"{ENV}:{noise}:{seed}" for noise in ("perlin", "white") for seed in (0, 1)
    }
    # One evaluation at 0 and one per 2048 steps; a train record per period.
    assert {k[2] for k in rows if k[0] == run["perlin", 0] and k[1] == "eval"} == {0, 2048, 4096}
    for seed in (0, 1):
        start = [rows[run[noise, seed], "eval", 0] for noise in ("perlin", "white")]
        # The same seed starts from the same networks under both noises.
        assert start[0]["return_mean"] == pytest.approx(start[1]["return_mean"], rel=1e-5)
        # Perlin's executed (clipped) actions are smoother than white's: about 0.5 against 1.0
        # for the untrained policy of std 1.
        assert start[0]["msj"] < 0.7 * start[1]["msj"]
        # Episodes last at most 999 steps: 1024 steps of each of 4 envs end at least 4.
        train = rows[run["perlin", seed], "train", 4096]
        assert train["episodes"] + rows[run["perlin", seed], "train", 2048]["episodes"] >= 4
        assert train["msj"] < 0.7 * rows[run["white", seed], "train", 4096]["msj"]
    assert jax_sweep.report.is_file()
    # A resumed sweep has nothing left to do.
    assert run_sweep(jax_sweep.config, jax_sweep.out, backend="jax").complete == 6


@pytest.mark.parametrize(
    ("n_noises", "n_lanes", "max_lanes", "width"),
    [(2, 100, 50, 50), (3, 300, 50, 48), (5, 20, 50, 20), (7, 70, 4, 4), (2, 4, 3, 2)],
)
def test_calls_hold_whole_seeds_where_they_fit(
    n_noises: int, n_lanes: int, max_lanes: int, width: int
) -> None:
    assert lane_width(n_noises, n_lanes, max_lanes) == width


def test_a_lane_width_below_one_is_refused() -> None:
    with pytest.raises(ValueError, match="max_lanes must be at least 1, got 0"):
        lane_width(2, 4, 0)


def test_an_interrupted_engine_sends_the_calls_that_ended(monkeypatch: pytest.MonkeyPatch) -> None:
    import perlin_rl.jax.ppo.trainer as trainer

    def first_call_then_interrupt(*args: object, on_part: LanePart, **kwargs: object) -> None:
        arrays = {name: np.zeros((2, 2)) for name in Evaluation._fields}
        arrays["timestep"][:] = [0, 2048]
        on_part([(0, 0), (1, 0)], Evaluation(**arrays))
        raise KeyboardInterrupt

    monkeypatch.setattr(trainer, "train_many", first_call_then_interrupt)
    monkeypatch.setattr(trainer, "MAX_LANES", 2)  # two calls of one seed each
    config = SweepConfig(envs=[ENV], noises=["perlin", "white"], seeds=2, timesteps=2048)
    sent: list[tuple] = []
    with pytest.raises(KeyboardInterrupt):
        train_programs(config, config.runs(), sent.append)
    done = [message[1] for message in sent if message[0] == "done"]
    assert done == [f"{ENV}:perlin:0", f"{ENV}:white:0"]
    # Each call's runs are announced as it begins: the driver fails only those if it dies.
    started = [message[1] for message in sent if message[0] == "start"]
    assert started == [done, [f"{ENV}:perlin:1", f"{ENV}:white:1"]]
    says = [message[1] for message in sent if message[0] == "say"]
    assert says[-1].startswith(f"jax: {ENV} call 1/2: 2/4 runs done, ")
    # A call's line comes before its runs: the driver stops reading at the last run.
    kinds = [message[0] for message in sent]
    assert kinds[-4:] == ["say", "done", "done", "start"]


@pytest.mark.slow
def test_a_k_speed_schedule_trains_beside_constant_lanes_that_keep_their_numbers() -> None:
    # Two rollouts of 4 x 512 steps: the schedule's speed is 0.1 for the first, 0.215 for the
    # second, and 0.33 at the final evaluation (progress 0).
    constant = {"k_speed": 0.2}
    schedule = {"k_speed": "lin_0.1_0.33"}
    runs = {
        name: train_many(
            ENV,
            ["perlin"] * 3,
            [3],
            timesteps=4096,
            eval_every=4096,
            eval_episodes=1,
            noise_params=[{"k_speed": 0.33}, {"k_speed": 0.1}, third],
        )
        for name, third in (("constant", constant), ("schedule", schedule))
    }
    # The constant lanes' evaluations are bit for bit the same beside a schedule as beside a
    # constant third lane (float bits depend on the CPU's vector units, so the reference is
    # computed here rather than stored).
    for field, mine, theirs in zip(
        runs["schedule"].evaluations._fields,
        runs["schedule"].evaluations,
        runs["constant"].evaluations,
        strict=True,
    ):
        assert np.array_equal(np.asarray(mine)[:2], np.asarray(theirs)[:2]), field
    msj = np.asarray(runs["schedule"].evaluations.msj)[:, 0]
    # The noisy evaluation's jerk follows the speed: about 0.06 at 0.1, 0.45 at 0.33.
    assert msj[2, 0] < 2 * msj[1, 0]
    assert msj[2, -1] > 4 * msj[1, -1]
    assert np.isfinite(np.asarray(runs["schedule"].evaluations.return_mean)).all()


@pytest.mark.slow
def test_a_lanes_noise_does_not_depend_on_the_other_noises_of_its_config() -> None:
    # HalfBeta with seed 0 alone, and second of two noises: the same noise, so the same
    # training noise and evaluations (before the fix, each branch's key was a split over the
    # noise list, and the two runs' noisy evaluations differed by 2 % at step 0). After the
    # update the two programs' float sums may associate otherwise: 1e-7 relative seen, 6e-8
    # absolute on a std of 4e-4 (a difference of near-equal returns).
    short = {"timesteps": 2048, "eval_every": 2048, "eval_episodes": 2, "n_envs": 2}
    alone = train_many(ENV, ["halfbeta"], [0], **short).evaluations
    beside = train_many(ENV, ["perlin", "halfbeta"], [0], **short).evaluations
    for field, mine, theirs in zip(alone._fields, alone, beside, strict=True):
        mine, theirs = np.asarray(mine)[0, 0], np.asarray(theirs)[1, 0]
        assert np.array_equal(mine[0], theirs[0]), field  # before any update
        np.testing.assert_allclose(mine, theirs, rtol=1e-4, atol=1e-6, err_msg=field)
    assert np.array_equal(np.asarray(alone.train_jerk_sum)[0], np.asarray(beside.train_jerk_sum)[1])
    assert not np.array_equal(np.asarray(beside.msj)[0], np.asarray(beside.msj)[1])


# Three noises on three seeds, in one call of 9 lanes or in calls of 3 (one seed each; padded
# to 4 on 2 devices): the published Perlin and pink noises (of the softplus std they were
# published with) and pink's default, which redraws its spare sequences across the lanes.
NOISES, SEEDS = ["perlin", "pink", "pink"], [3, 4, 5]
SHORT = {"timesteps": 2048, "eval_every": 2048, "eval_episodes": 1}
PUBLISHED = {
    "noise_params": [
        {"k_speed": 0.33, "field": "perlin-noise", "normalize": "constant"}
        | {"restart": "never", "lines": "shared"},
        {"seq_len": 16384, "restart": "never", "variance": "colorednoise"},
        {},
    ],
    "std": "softplus",
}


class SplitRuns(NamedTuple):
    """The lanes in calls of at most 3 lanes, and each call's (noise, seed) lanes."""

    runs: ManyRuns
    parts: list[list[tuple[int, int]]]


@pytest.fixture(scope="module")
def in_one_call() -> ManyRuns:
    """`NOISES` x `SEEDS` in one call (compiled once per module)."""
    return train_many(ENV, NOISES, SEEDS, **SHORT, **PUBLISHED)


@pytest.fixture(scope="module")
def in_calls_of_three() -> SplitRuns:
    """`NOISES` x `SEEDS` in calls of at most 3 lanes, on this process's one XLA device."""
    parts: list[list[tuple[int, int]]] = []

    def keep(lanes: list[tuple[int, int]], _: Evaluation) -> None:
        parts.append(lanes)

    runs = train_many(ENV, NOISES, SEEDS, max_lanes=3, on_part=keep, **SHORT, **PUBLISHED)
    return SplitRuns(runs, parts)


@pytest.mark.slow
def test_calls_of_fewer_lanes_give_the_same_numbers(
    in_one_call: ManyRuns, in_calls_of_three: SplitRuns
) -> None:
    # Calls of one seed each (3 lanes hold one whole seed of three noises), seed by seed.
    assert in_calls_of_three.parts == [[(0, s), (1, s), (2, s)] for s in range(3)]
    split, whole = in_calls_of_three.runs.evaluations, in_one_call.evaluations
    for got, want in zip(split, whole, strict=True):
        np.testing.assert_allclose(got, want, rtol=1e-4, atol=1e-4)


def test_the_engine_trains_the_configs_std(monkeypatch: pytest.MonkeyPatch) -> None:
    import perlin_rl.jax.ppo.trainer as trainer

    seen: dict[str, object] = {}

    def record(*args: object, std: str, **kwargs: object) -> None:
        seen["std"] = std
        seen["noise_params"] = kwargs["noise_params"]

    monkeypatch.setattr(trainer, "train_many", record)
    published = {"field": "perlin-noise", "normalize": "constant"}
    published.update(restart="never", lines="shared")
    config = SweepConfig(
        envs=[ENV],
        noises=[{"name": "perlin-published", "kind": "perlin", "noise_kwargs": published}],
        seeds=1,
        algo_kwargs={"policy_kwargs": {"std": "softplus"}},
    )
    train_programs(config, config.runs(), lambda message: None)
    # The SB3 configs' key reaches the actor; the noise's options reach make_jax_noise.
    assert seen["std"] == "softplus"
    assert seen["noise_params"] == [{"k_speed": 0.33, **published}]
    assert policy_std(SweepConfig(envs=[ENV], noises=["perlin"], seeds=1)) == "sb3"


def test_the_engine_hands_a_k_speed_schedule_to_the_jax_noise(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    import perlin_rl.jax.ppo.trainer as trainer

    seen: dict[str, object] = {}

    def record(*args: object, **kwargs: object) -> None:
        seen["noise_params"] = kwargs["noise_params"]

    monkeypatch.setattr(trainer, "train_many", record)
    arm = {"name": "perlin-lin", "kind": "perlin", "noise_kwargs": {"k_speed": "lin_0.1_0.33"}}
    config = SweepConfig(envs=[ENV], noises=[arm, "perlin"], seeds=1)
    train_programs(config, config.runs(), lambda message: None)
    assert seen["noise_params"] == [{"k_speed": "lin_0.1_0.33"}, {"k_speed": 0.33}]


@pytest.mark.slow
def test_lanes_train_with_the_softplus_std_and_the_published_noises(in_one_call: ManyRuns) -> None:
    runs = in_one_call
    assert runs.settings["std"] == "softplus" and runs.timesteps == 2048
    for field in runs.evaluations:
        assert np.all(np.isfinite(np.asarray(field)))
    returns = np.asarray(runs.evaluations.return_mean)
    # A seed's lanes start from the same networks (deterministic evaluation at step 0).
    np.testing.assert_allclose(returns[1:, :, 0], returns[:2, :, 0], rtol=1e-5)
    assert np.asarray(runs.evaluations.timestep).tolist() == [[[0, 2048]] * 3] * 3


def test_the_engine_trains_gsde_in_a_program_of_its_own(monkeypatch: pytest.MonkeyPatch) -> None:
    import perlin_rl.jax.ppo.trainer as trainer

    calls: list[tuple[list[str], list[int], list[dict]]] = []

    def record(env: str, noises: list[str], seeds: list[int], *args: object, **kwargs: object):
        calls.append((noises, seeds, kwargs["noise_params"]))

    monkeypatch.setattr(trainer, "train_many", record)
    config = SweepConfig(envs=[ENV], noises=["gsde", "perlin", "white"], seeds=2)
    train_programs(config, config.runs(), lambda message: None)
    # The noises' program first, then gSDE's with table 1's sde_sample_freq, each seed-major.
    assert calls == [
        (["perlin", "white"], [0, 1], [{"k_speed": 0.33}, {}]),
        (["gsde"], [0, 1], [{"sde_sample_freq": 4}]),
    ]


@pytest.mark.slow
def test_a_sweep_with_gsde_writes_both_programs_runs_to_the_store(jax_sweep: JaxSweep) -> None:
    _, rows = _stored(jax_sweep.out)
    for noise in ("perlin", "gsde"):
        for seed in (0, 1):
            run = f"{ENV}:{noise}:{seed}"
            assert {k[2] for k in rows if k[0] == run and k[1] == "eval"} == {0, 2048, 4096}
            assert np.isfinite(rows[run, "eval", 4096]["msj"])
            assert rows[run, "train", 4096]["msj"] > 0
    for seed in (0, 1):
        # gSDE's actor starts with the other arms' mean network of the same seed.
        start = [
            rows[f"{ENV}:{noise}:{seed}", "eval", 0]["return_mean"] for noise in ("perlin", "gsde")
        ]
        assert start[0] == pytest.approx(start[1], rel=1e-5)
    assert jax_sweep.report.is_file()


_ON_TWO_DEVICES = """
import json, sys
import numpy as np
from perlin_rl.jax.ppo.trainer import train_many
import jax
assert len(jax.local_devices()) == 2, jax.local_devices()
noises, seeds, short, published = json.loads(sys.argv[2])
runs = train_many("MountainCarContinuous-v0", noises, seeds, max_lanes=3, **short, **published)
np.save(sys.argv[1], np.stack([np.asarray(x) for x in runs.evaluations]))
"""


@pytest.mark.slow
def test_lanes_split_over_two_cpu_devices_give_the_same_numbers(
    tmp_path: Path, in_calls_of_three: SplitRuns
) -> None:
    # Calls of one seed's 3 lanes on 2 devices: each padded to 4, its lanes split 2 and 2;
    # against the same calls on one device.
    out = tmp_path / "two_devices.npy"
    env = {**os.environ, "XLA_FLAGS": "--xla_force_host_platform_device_count=2"}
    lanes = json.dumps([NOISES, SEEDS, SHORT, PUBLISHED])
    subprocess.run([sys.executable, "-c", _ON_TWO_DEVICES, str(out), lanes], env=env, check=True)
    want = np.stack([np.asarray(x) for x in in_calls_of_three.runs.evaluations])
    np.testing.assert_allclose(np.load(out), want, rtol=1e-4, atol=1e-4)


@pytest.mark.slow
@pytest.mark.parametrize("sender", ["ctrl-c", "timeout"])
def test_a_signal_while_the_engine_compiles_stops_the_sweep_cleanly(
    tmp_path: Path, sender: str
) -> None:
    # Issue 28 item 4: Ctrl-C reaches the whole group; `timeout` signals the driver, then it.
    out, log = tmp_path / "out", tmp_path / "log"
    argv = [sys.executable, "-m", "perlin_rl.cli", "sweep", "--backend", "jax", "--env", ENV]
    argv += ["--noises", "white", "--seeds", "1", "--timesteps", "2048", "--out", str(out)]
    argv += ["--set", "eval_every=2048", "--set", "eval_episodes=1"]
    env = {**os.environ, "PYTHONPATH": os.pathsep.join(sys.path)}
    with open(log, "w") as output:
        driver = subprocess.Popen(
            argv, env=env, stdout=output, stderr=subprocess.STDOUT, start_new_session=True
        )
    try:
        deadline = time.monotonic() + 180
        while "jax: compiling" not in log.read_text():
            assert time.monotonic() < deadline and driver.poll() is None, log.read_text()
            time.sleep(0.2)
        time.sleep(1.0)  # into tracing and compiling
        if sender == "ctrl-c":
            os.killpg(driver.pid, signal.SIGINT)
        else:
            os.kill(driver.pid, signal.SIGTERM)
            os.killpg(driver.pid, signal.SIGTERM)
        driver.wait(timeout=60)
    finally:
        with suppress(ProcessLookupError):
            os.killpg(driver.pid, signal.SIGKILL)
    text = log.read_text()
    assert driver.returncode == 130, text
    assert "stopping: finished runs are kept, rerun to resume" in text
    assert "Traceback" not in text and "Fatal Python error" not in text
    with ResultsStore.in_dir(out, readonly=True) as store:
        assert store.counts() == {"pending": 1, "running": 0, "complete": 0, "failed": 0}
