# The sweep of `perlin-rl demo`: MountainCarContinuous, Perlin against white noise, 2 seeds,
# a short budget (a few minutes on 2 cores). Rerun it alone with
#   perlin-rl sweep --config experiments/demo.yaml --out demo-out/sweep
envs: [MountainCarContinuous-v0]
noises: [perlin, white]
seeds: 2
timesteps: 40960
eval_every: 8192
eval_episodes: 4
