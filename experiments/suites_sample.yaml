# Issue 6, one task of each benchmark suite at a strongly reduced budget: PPO with each suite's
# preset (appendix C), all five noises, 3 seeds, 50k steps per run (the paper trains 1M-2M+).
# The maze task is gymnasium-robotics' PointMaze (suite d4rlmaze; called mujocomaze when it ran).
#   perlin-rl sweep --config experiments/suites_sample.yaml --out runs/suites_sample
envs:
  - dmc/cartpole-swingup
  - pybullet/HopperBulletEnv-v0
  - metaworld/reach-v3
  - d4rlmaze/PointMaze_UMazeDense-v3
noises: [perlin, white, gsde, pink, halfbeta]
seeds: 3
timesteps: 50000
eval_every: 10000
eval_episodes: 5
