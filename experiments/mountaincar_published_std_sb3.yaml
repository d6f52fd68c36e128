# Issue 11, run 2 (half 1 of 2): the published code's noises, (3) of the issue, against our
# defaults on MountainCarContinuous-v0, both with SB3's state-independent log_std. The
# "-published-noise" arms are the noise as perlin-rl/Perlin_RL runs it: Perlin on the
# perlin-noise package's field divided by pi/20, one step counter never restarted at episode
# ends, every env on further lines of one field; pink and HalfBeta as one sequence of 2^14
# steps per env and dimension, cycled, at colorednoise's own variance. Half 2 (std: softplus)
# is mountaincar_published_std_softplus.yaml.
# The samples reading is run 1's default; set it to run 1's verdict before starting.
#   perlin-rl sweep --config experiments/mountaincar_published_std_sb3.yaml \
#       --out results/mountaincar_published_std_sb3
envs: [MountainCarContinuous-v0]
seeds: 10
timesteps: 300000
eval_every: 20000
eval_episodes: 5
samples: total
noises:
  - perlin
  - pink
  - halfbeta
  - name: perlin-published-noise
    kind: perlin
    noise_kwargs: {field: perlin-noise, normalize: constant, restart: never, lines: shared}
  - name: pink-published-noise
    kind: pink
    noise_kwargs: {seq_len: 16384, restart: never, variance: colorednoise}
  - name: halfbeta-published-noise
    kind: halfbeta
    noise_kwargs: {seq_len: 16384, restart: never, variance: colorednoise}
