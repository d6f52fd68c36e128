# Issue 14's runs at scale: PPO (the base preset, appendix C table 1) on MountainCarContinuous-v0
# with the jax engine (perlin_rl.jax, every (noise, seed) vmapped, 48 lanes per call), under the
# "per_env" reading of appendix C's n_steps; 100 seeds x 500k steps. The gSDE
# arm is jax_mountaincar_scale_gsde_per_env.yaml, a store of its own, so this one keeps resuming.
#   perlin-rl sweep --config experiments/jax_mountaincar_scale_per_env.yaml --backend jax \
#       --out results/jax_mountaincar_scale_per_env
envs: [MountainCarContinuous-v0]
seeds: 100
timesteps: 500000
eval_every: 50000
eval_episodes: 5
samples: per_env
noises: [perlin, white, pink, halfbeta]
