# Issue 11, run 1: MountainCarContinuous-v0 (paper fig. 6a/6b) at the paper's 20 seeds, under
# the "total" reading of appendix C's "number samples (n_steps)": 2048 samples per rollout over
# the 4 envs, SB3 n_steps = 512. Twin of mountaincar_samples_per_env.yaml.
#   perlin-rl sweep --config experiments/mountaincar_samples_total.yaml \
#       --out results/mountaincar_samples_total
envs: [MountainCarContinuous-v0]
noises: [perlin, white, gsde, pink, halfbeta]
seeds: 20
timesteps: 300000
eval_every: 20000
eval_episodes: 5
samples: total
