# An example of named noise arms: Perlin's k_speed and its two normalisers against white noise
# on MountainCarContinuous, 5 seeds. The budget is illustrative; raise timesteps for results.
#   perlin-rl sweep --config experiments/example_kspeed.yaml --out runs/kspeed
envs: [MountainCarContinuous-v0]
seeds: 5
timesteps: 200000
eval_every: 10000
noises:
  - white
  - {name: perlin-k0.1, kind: perlin, noise_kwargs: {k_speed: 0.1}}
  - {name: perlin-k0.33, kind: perlin, noise_kwargs: {k_speed: 0.33}}
  - {name: perlin-k0.66, kind: perlin, noise_kwargs: {k_speed: 0.66}}
  - {name: perlin-quantile, kind: perlin, noise_kwargs: {normalize: quantile}}
