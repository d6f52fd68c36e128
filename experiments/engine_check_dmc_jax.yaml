# Issue 24's cross-check of learning on DMC, the jax side: the runs of
# experiments/engine_check_dmc.yaml (PPO with Perlin noise at k_speed 0.33 and white noise on
# dmc/cartpole-swingup and dmc/cheetah-run, 5 seeds x 500k steps, the base preset under the
# "per_env" reading, 5 deterministic and 5 noisy evaluation episodes every 50k steps) on the jax
# engine, whose DMC tasks are envpool 1.2.5's C++ ports of dm_control. The same seeds of the
# same arms as fig8b_dmc.yaml, so that store's seeds 0-4 of these arms will repeat these runs.
# Cost estimate (bench/jax_real_physics.py on the idle 2-core machine: 21.7k and 30.5k steady
# training steps/s at 20 lanes; here 10 lanes per task): about 8 min per task with the
# evaluations, pools and compile, about 15 min on both cores. Committed before it runs.
#   perlin-rl sweep --config experiments/engine_check_dmc_jax.yaml --backend jax \
#       --out results/engine_check_dmc_jax
envs: [dmc/cartpole-swingup, dmc/cheetah-run]
noises: [perlin, white]
seeds: 5
timesteps: 500000
eval_every: 50000
eval_episodes: 5
samples: per_env
