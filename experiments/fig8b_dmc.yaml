# Issue 25 run 2, figure 8b: the dmc suite's 17 tasks (dm_control, the colored-noise study's
# selection) on the jax engine, whose DMC tasks are envpool 1.2.5's C++ ports of dm_control
# (perlin_rl.envs.dmc_pool; same observation layout, 1000-step episodes, no action repeat;
# checked against our dm_control env by the law of open-loop returns, docs/jax.md), PPO with
# the base preset under the "per_env" reading, the five noises of the paper, 10 seeds x 500k
# steps (the issue's floor: 1M would not fit in about 10 hours of both cores), 5 deterministic
# and 5 noisy evaluation episodes every 50k steps.
#   perlin-rl sweep --config experiments/fig8b_dmc.yaml --backend jax --out results/fig8b_dmc
suites: [dmc]
noises: [perlin, white, gsde, pink, halfbeta]
seeds: 10
timesteps: 500000
eval_every: 50000
eval_episodes: 5
samples: per_env
