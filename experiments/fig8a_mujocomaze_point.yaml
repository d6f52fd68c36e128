# Issue 25 run 3, figure 8a: the Point tasks of the `mujocomaze` suite (our port of mujoco-maze
# 0.2.0) on the jax engine, which steps every env with the gymnasium env's own step on the host
# (perlin_rl.jax.envs.maze_host, envs/mujoco_maze/batch.MazeEnvBatch: contacts, blocks and balls
# bit for bit). One version of each of the port's 11 Point tasks, the sparse goal reward: v1 (1
# at the goal, -0.0001 per step; v0 is the same env but for Billiard's distance reward, v2 and
# up are subgoal, bandit or no-reward variants), without PointFall, whose goal the Point cannot
# reach (docs/envs.md), so every noise would tie there. The paper's text names no task of figure 8a
# (or of its figures 10-11: images only). PPO with the suite's preset (base) under the "per_env"
# reading, the paper's five noises, 10 seeds x 500k steps (516,096 trained: whole 57,344-step
# evaluation periods), 5 deterministic and 5 noisy evaluation episodes every 50k steps, as
# fig8b_dmc.yaml: 500 runs, 40 lanes of the four noises and 10 of gSDE per task.
# Cost, an upper bound: at most 616k env steps per run (516k training, 100k evaluation), 308M in
# all. The host step of these tasks, measured in one process (160 envs, random actions, best of
# 3 x 100 steps, niced beside the fig7 sweep and development jobs, load average 14 on the 2
# cores): 3.4k to 3.9k env steps/s (Billiard, BlockMaze, Corridor, Push), 4.6k (TRoom), 5.2k to
# 5.4k (UMaze, SquareRoom), 6.4k (SimpleRoom, 4Rooms), 8.6k (2Rooms), against 14.2k for the
# PointBatch step of fig7_maze_v1_static.yaml in the same process: 1.7 to 4.2 times its cost.
# Scaled by that ratio as if the engine's whole step cost did (the PPO half does not), the sweep
# is 943M fig7-maze env steps: about 14 h of both cores at the rate of fig7's plan (19k env
# steps/s in all, 197M steps in about 3 h per maze), up to 33 h at the 8k/s of fig7's first call
# beside development jobs; plus 20 compilations, 25 s to 281 s each in a 1-seed x 4,096-step
# check of all ten tasks (50/50 runs complete, /tmp store, under that load).
#   perlin-rl sweep --config experiments/fig8a_mujocomaze_point.yaml --backend jax \
#       --out results/fig8a_mujocomaze_point
envs:
  - mujocomaze/PointSimpleRoom-v1
  - mujocomaze/PointSquareRoom-v1
  - mujocomaze/PointUMaze-v1
  - mujocomaze/PointPush-v1
  - mujocomaze/Point2Rooms-v1
  - mujocomaze/Point4Rooms-v1
  - mujocomaze/PointTRoom-v1
  - mujocomaze/PointBlockMaze-v1
  - mujocomaze/PointCorridor-v1
  - mujocomaze/PointBilliard-v1
noises: [perlin, white, gsde, pink, halfbeta]
seeds: 10
timesteps: 500000
eval_every: 50000
eval_episodes: 5
samples: per_env
