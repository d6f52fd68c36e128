import pytest

from perlin_rl.experiments.config.parsing import validate
from perlin_rl.experiments.config.run_config import RunConfig
from perlin_rl.experiments.engines.sb3_engine import run_dir_name, run_training

CONFIG = {
    "env": "MountainCarContinuous-v0",
    "noise": "perlin",
    "seed": 3,
    "timesteps": 1024,
    "eval_every": 512,
    "eval_episodes": 1,
    "save_model": True,
    "algo_kwargs": {"n_steps": 64, "batch_size": 64, "n_epochs": 2},
}


def test_run_dir_names_are_file_safe():
    assert run_dir_name("dmc/cartpole-swingup_sparse:perlin:3") == (
        "dmc_cartpole-swingup_sparse__perlin__3"
    )


@pytest.mark.slow
def test_a_run_is_reproducible_and_writes_its_logs_and_model(tmp_path):
    config = validate(RunConfig, CONFIG)
    first = run_training(config, tmp_path)
    assert [(r.kind, r.timestep) for r in first if r.kind == "eval"] == [
        ("eval", 0),
        ("eval", 512),
        ("eval", 1024),
    ]
    assert [r.timestep for r in first if r.kind == "train"] == [256, 512, 768, 1024]
    evals = [r for r in first if r.kind == "eval"]
    assert all(r.episodes == 1 and r.msj is not None and r.success_rate is None for r in evals)
    name = run_dir_name(config.run_id)
    assert any((tmp_path / "tb" / name).iterdir())
    assert (tmp_path / "models" / f"{name}.zip").is_file()
    assert (tmp_path / "models" / f"{name}.vecnormalize.pkl").is_file()
    assert run_training(config, None) == first


@pytest.mark.slow
def test_evaluations_do_not_change_the_training():
    # The noisy evaluation episodes must not draw from the training's noise or RNGs.
    base = {**CONFIG, "noise": "white", "save_model": False}
    often = run_training(validate(RunConfig, {**base, "eval_every": 256}))
    rarely = run_training(validate(RunConfig, {**base, "eval_every": 10**6}))
    assert len([r for r in often if r.kind == "eval"]) == 5
    assert [r for r in often if r.kind == "train"] == [r for r in rarely if r.kind == "train"]


@pytest.mark.slow
def test_a_budget_off_the_rollout_grid_ends_the_curve_in_one_final_evaluation():
    # 4 envs x 64 steps: training stops at 1024, past the budget of 1000; the evaluation
    # scheduled at 1000 is the final one, at 1024, not a second point beside it.
    config = validate(RunConfig, {**CONFIG, "timesteps": 1000, "save_model": False})
    records = run_training(config, None)
    assert [r.timestep for r in records if r.kind == "eval"] == [0, 512, 1024]


def test_env_kwargs_build_the_training_and_evaluation_envs():
    # A 20-step time limit: 4 envs x 256 steps end 4 x 12 training episodes, where the
    # registry's 999 steps would end none; each evaluation episode is 20 steps of -0.1 a^2 <= 0.
    config = validate(
        RunConfig,
        {**CONFIG, "save_model": False, "env_kwargs": {"max_episode_steps": 20}},
    )
    records = run_training(config, None)
    assert sum(r.episodes for r in records if r.kind == "train") == 48
    assert all(-2.0 <= r.return_mean <= 0.0 for r in records if r.kind == "eval")


@pytest.mark.slow
def test_a_k_speed_schedule_runs_through_the_sb3_engine():
    # The engine passes the progress callback: without it the first rollout would be refused.
    noise = {"name": "perlin-lin", "kind": "perlin", "noise_kwargs": {"k_speed": "lin_0.05_0.33"}}
    config = validate(RunConfig, {**CONFIG, "noise": noise, "save_model": False})
    records = run_training(config, None)
    assert [r.timestep for r in records if r.kind == "eval"] == [0, 512, 1024]
    assert all(r.msj is not None for r in records if r.kind == "eval")
