# Issue 27 section 2, k_speed schedules on MountainCarContinuous-v0: PPO (base preset, appendix C
# table 1) on the jax engine (every (noise, seed) vmapped), the "per_env" reading of n_steps, 20
# seeds x 500k steps (516,096 trained: 9 evaluation periods of 57,344), 5 deterministic and 5
# noisy evaluation episodes every 50k steps, as jax_mountaincar_scale_per_env.yaml. Arms: Perlin
# slow to fast (k_speed 0.05 -> 0.33 and 0.1 -> 0.33, linear in SB3's progress_remaining, set
# at each rollout's start), Perlin fixed at 0.1 and at the paper's 0.33, HalfBeta, and gSDE
# (trained in a program of its own).
# Cost estimate from docs/results.md ("The sweeps: configs, budgets and wall times"): a call of
# 48 lanes of these 516,096 steps took 10 to 11 min beside other sweeps; the five noise arms x
# 20 seeds are two calls of 50 lanes, about 22 min; gSDE's 20 lanes one call, 5 to 16 min (its
# calls of 50 lanes took 11 min alone, 19 to 39 min beside SB3 runs): about half an hour on both
# cores.
#   perlin-rl sweep --config experiments/kspeed_schedule_mountaincar.yaml --backend jax \
#       --out results/kspeed_schedule_mountaincar
envs: [MountainCarContinuous-v0]
seeds: 20
timesteps: 500000
eval_every: 50000
eval_episodes: 5
samples: per_env
noises:
  - {name: perlin-lin0.05-0.33, kind: perlin, noise_kwargs: {k_speed: lin_0.05_0.33}}
  - {name: perlin-lin0.1-0.33, kind: perlin, noise_kwargs: {k_speed: lin_0.1_0.33}}
  - {name: perlin-k0.1, kind: perlin, noise_kwargs: {k_speed: 0.1}}
  - perlin
  - halfbeta
  - gsde
