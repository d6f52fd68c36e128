# Issue 11, run 1: MountainCarContinuous-v0 (paper fig. 6a/6b) at the paper's 20 seeds, under
# the "per_env" reading of appendix C's "number samples (n_steps)": SB3's own per-env n_steps =
# 2048, 8192 samples per rollout over the 4 envs. Twin of mountaincar_samples_total.yaml.
#   perlin-rl sweep --config experiments/mountaincar_samples_per_env.yaml \
#       --out results/mountaincar_samples_per_env
envs: [MountainCarContinuous-v0]
noises: [perlin, white, gsde, pink, halfbeta]
seeds: 20
timesteps: 300000
eval_every: 20000
eval_episodes: 5
samples: per_env
