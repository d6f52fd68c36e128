# Issue 24's cross-check of learning on DMC, the SB3 side: PPO with Perlin noise (k_speed 0.33)
# and white noise on dmc/cartpole-swingup and dmc/cheetah-run, 5 seeds x 500k steps, with the
# preset, reading and evaluations of experiments/fig8b_dmc.yaml, whose seeds 0-4 of the same
# arms are the jax engine's side (envpool's ports). Committed before it runs.
#   perlin-rl sweep --config experiments/engine_check_dmc.yaml --out results/engine_check_dmc
envs: [dmc/cartpole-swingup, dmc/cheetah-run]
noises: [perlin, white]
seeds: 5
timesteps: 500000
eval_every: 50000
eval_episodes: 5
samples: per_env
