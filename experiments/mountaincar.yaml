# Issue 6, MountainCarContinuous-v0 (paper fig. 6a/6b): PPO with the base preset (appendix C,
# table 1), all five noises, 10 seeds, a reduced budget of 100k steps per run.
#   perlin-rl sweep --config experiments/mountaincar.yaml --out runs/mountaincar
envs: [MountainCarContinuous-v0]
noises: [perlin, white, gsde, pink, halfbeta]
seeds: 10
timesteps: 100000
eval_every: 10000
eval_episodes: 5
