# Issue 11, run 2 (half 2 of 2): the published code's per-state std, (2) of the issue,
# softplus(Linear(latent) + initial std 1.0), alone ("-softplus-std" arms, our noises) and
# with the published noises ("-published" arms: (2) + (3), the published configuration), on
# MountainCarContinuous-v0. Half 1 (SB3's log_std) is mountaincar_published_std_sb3.yaml;
# the std is a policy argument, so it is one value per sweep.
# The samples reading is run 1's default; set it to run 1's verdict before starting.
#   perlin-rl sweep --config experiments/mountaincar_published_std_softplus.yaml \
#       --out results/mountaincar_published_std_softplus
envs: [MountainCarContinuous-v0]
seeds: 10
timesteps: 300000
eval_every: 20000
eval_episodes: 5
samples: total
algo_kwargs:
  policy_kwargs: {std: softplus}
noises:
  - {name: perlin-softplus-std, kind: perlin}
  - {name: pink-softplus-std, kind: pink}
  - {name: halfbeta-softplus-std, kind: halfbeta}
  - name: perlin-published
    kind: perlin
    noise_kwargs: {field: perlin-noise, normalize: constant, restart: never, lines: shared}
  - name: pink-published
    kind: pink
    noise_kwargs: {seq_len: 16384, restart: never, variance: colorednoise}
  - name: halfbeta-published
    kind: halfbeta
    noise_kwargs: {seq_len: 16384, restart: never, variance: colorednoise}
