# Issue 14's runs at scale, the gSDE arm: PPO (the base preset, appendix C table 1, gSDE's
# column: 20 epochs, batch 2048, sde_sample_freq 4) on MountainCarContinuous-v0 with the jax
# engine (perlin_rl.jax.ppo.gsde, every seed vmapped, 50 lanes per call), under the "per_env"
# reading of appendix C's n_steps; 100 seeds x 500k steps. The other four noises are in
# jax_mountaincar_scale_per_env.yaml (a store of its own, so that one keeps resuming).
#   perlin-rl sweep --config experiments/jax_mountaincar_scale_gsde_per_env.yaml --backend jax \
#       --out results/jax_mountaincar_scale_gsde_per_env
envs: [MountainCarContinuous-v0]
seeds: 100
timesteps: 500000
eval_every: 50000
eval_episodes: 5
samples: per_env
noises: [gsde]
