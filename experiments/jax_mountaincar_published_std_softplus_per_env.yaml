# Issue 11, run 2 on the jax engine: experiments/mountaincar_published_std_softplus.yaml (the published code's noises and std, each alone
# and together, against our defaults) under the "per_env" reading of n_steps; 10 seeds x 300k,
# evaluation every 50k steps (5 + 5 episodes).
#   perlin-rl sweep --config experiments/jax_mountaincar_published_std_softplus_per_env.yaml --backend jax \
#       --out results/jax_mountaincar_published_std_softplus_per_env
envs: [MountainCarContinuous-v0]
seeds: 10
timesteps: 300000
eval_every: 50000
eval_episodes: 5
samples: per_env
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
